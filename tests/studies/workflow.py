#!/usr/bin/env python3
"""The study workflow (studies/Snakefile) on its smoke configuration, three tiny sweep points.

    workflow.py run     FLUIDIZE_BIN OUTDIR    # snakemake -c 2: every figure and the report
    workflow.py resume  FLUIDIZE_BIN OUTDIR    # killed after the first point, resumed
    workflow.py slurm   FLUIDIZE_BIN OUTDIR    # through --slurm on a single-node Slurm started here

`run` checks the report, every figure and that each figure's CSV has the columns of the committed
reference table studies/reference/<figure>.csv (the full study's numbers). `resume` runs the
points one at a time, kills snakemake (SIGTERM to its process group) once the first point is
complete (its inject.done exists), reruns with --rerun-incomplete and checks that the finished point was not
run again (same summary.json, one log line per point) and that the others were; the rerun passes
`--config RESUME=1`, so a point the kill left with a checkpoint goes on from it (its summary.json
says so). `slurm` generates
a munge key and a minimal slurm.conf in OUTDIR, starts munged, slurmctld and slurmd, runs the same
sweep with `snakemake --slurm` and checks that the points ran as Slurm jobs; it exits 77 (skipped)
with the reason when Slurm cannot be started on this machine (no root, no munge).
"""
import csv
import glob
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SNAKEFILE = os.path.join(ROOT, "studies", "Snakefile")
SMOKE = os.path.join(ROOT, "studies", "config", "smoke.yaml")
SKIP = 77


def fail(msg):
    print("workflow test: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def snakemake(binary, out, *extra, env=None, config=(), **kw):
    cmd = ["snakemake", "-s", SNAKEFILE, "--configfile", SMOKE, "--config", f"out={out}", f"fluidize={binary}",
           *config, "--directory", out, *extra]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, **kw)


def summaries(out):
    """summary.json of the complete points (inject.done beside it; a killed point has a summary.json
    with complete = false and no marker)."""
    return sorted(os.path.join(os.path.dirname(m), "summary.json")
                  for m in glob.glob(os.path.join(out, "runs", "*", "inject.done")))


def check_run(out):
    report = os.path.join(out, "report", "REPORT.md")
    if not os.path.exists(report):
        fail("no report/REPORT.md")
    text = open(report, encoding="utf-8").read()
    for fig in ("dimensionless_aperture_curves", "DEM_diagram", "analytical_diagram", "effective_stress_map_wide"):
        png = os.path.join(out, "figures", fig + ".png")
        if not os.path.exists(png) or os.path.getsize(png) < 1000:
            fail(f"figure {fig}.png missing or empty")
        if f"![{fig}]" not in text:
            fail(f"REPORT.md does not show {fig}")
        ref = os.path.join(ROOT, "studies", "reference", fig + ".csv")
        got = os.path.join(out, "figures", fig + ".csv")
        if os.path.exists(ref):
            if not os.path.exists(got):
                fail(f"{fig}.csv missing (the reference table has one)")
            rh = next(csv.reader(open(ref)))
            gh = next(csv.reader(open(got)))
            if rh != gh:
                fail(f"{fig}.csv columns {gh} differ from the reference table's {rh}")
            rows = list(csv.DictReader(open(got)))
            if not rows:
                fail(f"{fig}.csv has no row")
    if len(summaries(out)) != 3:
        fail(f"{len(summaries(out))} points run, expected 3")
    print(f"workflow test: run: report, 4 figures, 3 points in {out}")


def run(binary, out):
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    r = snakemake(binary, out, "-c", "2")
    if r.returncode != 0:
        fail("snakemake -c 2 failed:\n" + r.stderr[-3000:])
    check_run(out)
    again = snakemake(binary, out, "-c", "2", "-n")
    if "Nothing to be done" not in again.stdout + again.stderr:
        fail("a second snakemake over a complete study would run jobs again:\n" + again.stdout[-2000:])


def resume(binary, out):
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    # one job at a time, so that the kill lands while the second point runs
    cmd = ["snakemake", "-s", SNAKEFILE, "--configfile", SMOKE, "--config", f"out={out}", f"fluidize={binary}",
           "--directory", out, "-c", "1", "runs"]
    log = os.path.join(out, "first.log")
    with open(log, "w") as lf:
        p = subprocess.Popen(cmd, stdout=lf, stderr=subprocess.STDOUT, start_new_session=True)

    def running_checkpoint():
        # a point that is not complete and has written its first checkpoint (at its first level end)
        for c in glob.glob(os.path.join(out, "runs", "*", "checkpoint.bin")):
            if not os.path.exists(os.path.join(os.path.dirname(c), "inject.done")):
                return True
        return False

    def ready():
        # the first point complete (snakemake's own "done" line) and the second one past its first
        # level, so that the kill leaves it a checkpoint to resume from
        with open(log, encoding="utf-8", errors="replace") as f:
            return bool(summaries(out)) and "steps (" in f.read() and running_checkpoint()

    deadline = time.time() + 300
    while time.time() < deadline and not ready():
        if p.poll() is not None:
            fail("snakemake ended before the second point had a checkpoint")
        time.sleep(0.02)
    if not ready():
        fail("no point finished and the next checkpointed within 300 s")
    first = summaries(out)[0]
    stamp = (os.path.getmtime(first), open(first).read())
    os.killpg(p.pid, signal.SIGTERM)
    try:
        p.wait(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    done = summaries(out)
    if len(done) == 3:
        fail("every point finished before the kill: nothing to resume (the test did not test)")
    # the killed point (SIGTERM: it wrote a checkpoint, unless the signal came before its loop
    # began) goes on from its checkpoint with RESUME=1
    checkpointed = sorted(os.path.dirname(c) for c in glob.glob(os.path.join(out, "runs", "*", "checkpoint.bin"))
                          if not os.path.exists(os.path.join(os.path.dirname(c), "inject.done")))
    if not checkpointed:
        fail("the killed point left no checkpoint: the resume from one was not tested")
    r = snakemake(binary, out, "-c", "2", "--rerun-incomplete", "runs", config=["RESUME=1"])
    if r.returncode != 0:
        fail("the resumed snakemake failed:\n" + r.stderr[-3000:])
    for d in checkpointed:
        s = json.load(open(os.path.join(d, "summary.json")))
        if not (s.get("complete") is True and s.get("checkpoints", {}).get("resumed") is True):
            fail(f"{d} had a checkpoint but was not resumed from it with RESUME=1 ({s.get('checkpoints')})")
    if (os.path.getmtime(first), open(first).read()) != stamp:
        fail(f"the finished point {first} was run again")
    ran = r.stdout + r.stderr
    jobs = ran.count("rule inject:")
    if jobs != 3 - len(done):
        fail(f"the resume ran {jobs} inject jobs, expected {3 - len(done)} (the points missing after the kill)")
    if len(summaries(out)) != 3:
        fail("not every point finished after the resume")
    print(f"workflow test: resume: killed with {len(done)} of 3 points done; the resume ran the {jobs} missing ones, "
          f"{len(checkpointed)} from its checkpoint (RESUME=1)")


# --- a single-node Slurm ---------------------------------------------------------------------------
def start_slurm(d):
    """munged + slurmctld + slurmd in folder d; returns (env, reason_if_not)."""
    for tool in ("munged", "slurmctld", "slurmd", "sbatch", "scontrol"):
        if not shutil.which(tool) and not os.path.exists(f"/usr/sbin/{tool}"):
            return None, f"{tool} not installed (Debian slurm-wlm, munge)"
    if os.geteuid() != 0:
        return None, "not root: munged and slurmd need root here"
    host = socket.gethostname().split(".")[0]
    for sub in ("spool", "state", "log", "munge"):
        os.makedirs(os.path.join(d, sub), exist_ok=True)
    key = os.path.join(d, "munge", "munge.key")
    with open(key, "wb") as f:
        f.write(os.urandom(1024))
    os.chmod(key, 0o400)
    sock = os.path.join(d, "munge", "munge.socket")
    r = subprocess.run(["/usr/sbin/munged", "--force", f"--key-file={key}", f"--socket={sock}",
                        f"--pid-file={d}/munge/munged.pid", f"--log-file={d}/munge/munged.log",
                        f"--seed-file={d}/munge/munged.seed"], capture_output=True, text=True)
    if r.returncode != 0:
        return None, "munged did not start: " + (r.stderr or r.stdout).strip()[-300:]
    conf = os.path.join(d, "slurm.conf")
    with open(conf, "w") as f:
        f.write(f"""ClusterName=fluidizetest
SlurmctldHost={host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={sock}
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=3600
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={host} CPUs={os.cpu_count()} RealMemory=4000 State=UNKNOWN
PartitionName=fluidize Nodes={host} Default=YES MaxTime=INFINITE State=UP
""")
    env = dict(os.environ, SLURM_CONF=conf, USER=os.environ.get("USER", "root"))  # snakemake reads USER
    for daemon in ("slurmctld", "slurmd"):
        r = subprocess.run([f"/usr/sbin/{daemon}", "-f", conf], env=env, capture_output=True, text=True)
        if r.returncode != 0:
            return None, f"{daemon} did not start: " + (r.stderr or r.stdout).strip()[-300:]
    deadline = time.time() + 60
    while time.time() < deadline:
        r = subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True)
        if r.returncode == 0 and r.stdout.strip() in ("idle", "mixed", "allocated"):
            return env, None
        time.sleep(1)
    return None, "the node did not become idle in 60 s (sinfo: " + r.stdout.strip() + r.stderr.strip() + ")"


def stop_slurm(d, env):
    subprocess.run(["scontrol", "shutdown"], env=env, capture_output=True)
    for pid_file in ("slurmd.pid", "slurmctld.pid", "munge/munged.pid"):
        try:
            os.kill(int(open(os.path.join(d, pid_file)).read().split()[0]), signal.SIGTERM)
        except (OSError, ValueError):
            pass


def slurm(binary, out):
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    d = os.path.join(out, "slurm")
    env, why = start_slurm(d)
    if env is None:
        print("workflow test: slurm: SKIPPED: " + why)
        sys.exit(SKIP)
    try:
        r = snakemake(binary, out, "--slurm", "-j", "3", "--default-resources", "slurm_partition=fluidize",
                      "runtime=10", "mem_mb=500", "--latency-wait", "10", "--max-status-checks-per-second", "1",
                      env=env, timeout=900)
        if r.returncode != 0:
            fail("snakemake --slurm failed:\n" + r.stderr[-3000:])
        check_run(out)
        ids = r.stdout.count("SLURM jobid") + r.stderr.count("SLURM jobid")
        if ids != 3:
            fail(f"{ids} jobs went through Slurm, expected the 3 points (figures and report are local rules)")
        print(f"workflow test: slurm: {ids} jobs submitted to the single-node Slurm, report written")
    finally:
        stop_slurm(d, env)


if __name__ == "__main__":
    if len(sys.argv) != 4 or sys.argv[1] not in ("run", "resume", "slurm"):
        sys.exit(__doc__)
    {"run": run, "resume": resume, "slurm": slurm}[sys.argv[1]](os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3]))
