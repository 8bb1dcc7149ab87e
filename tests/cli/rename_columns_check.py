#!/usr/bin/env python3
"""tools/rename_columns.py maps the headers the verbs wrote before the unit names (as they were
in 0.x, spelled out here) onto exactly the dictionary of `fluidize columns --json`, and leaves a
renamed folder alone the second time.

Usage: rename_columns_check.py FLUIDIZE SOURCE_DIR WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

OLD = {
    ("levels.csv", "OUT/levels.csv"):
        "q_star,Q,p_star,p_star_std,p_inlet_pa,qk_star,height,porosity,steady,sim_time_s,wall_time_s,level,direction,"
        "steps,qk_pfv_star,p_star_sem,oscillation_period_s,extended,porosity_laguerre,cavity_height,regime,bubbling,"
        "cavity_height_motion",
    ("series.csv", "OUT/series.csv|inject"):
        "time_s,level,Q,q_star,p_inlet_pa,p_star,height,kinetic_energy_j,column_peak_height,column_peak_porosity",
    ("measure/measure.csv", "OUT/measure/measure.csv"):
        "level,q_star,direction,p_star,p_star_std,p_fluctuation,qk_pfv_star,height,porosity,porosity_laguerre,"
        "porosity_bulk,cavity_height,regime,bubbling,bubble_rises,fluidized_fraction,column_peak_height,"
        "column_peak_porosity,cavity_analytic,cavity_analytic_k0,p_error_inlet_max,p_error_far_mean,time_s,"
        "cavity_height_m,cavity_height_motion,cavity_height_motion_m,regime_motion",
    ("measure/fields_0003.csv", "OUT/measure/fields_NNNN.csv"):
        "i,j,x,y,x_star,y_star,solid_fraction,porosity,porosity_laguerre,sigma_xx,sigma_yy,sigma_zz,sigma_xy,"
        "sigma_star,sigma_yy_mean,sigma_star_mean,velocity_x,velocity_y,speed,pressure,p_star,sigma_yy_slab,"
        "speed_slab,porosity_slab,moving,moving_connected,sigma_ratio,fluidized,connected,chimney_path,"
        "p_analytic_star,p_error,sigma_star_analytic,sigma_star_analytic_k0",
    ("deposit/series.csv", "OUT/series.csv|deposit"):
        "phase,step,time_s,kinetic_J,kinetic_translation_J,unbalanced,height_m,top_m,contacts",
    ("a/diagram.csv", "OUT/diagram.csv"): "a_star,cavity_qk,chimney_qk,cavity_qstar,chimney_qstar,cavity_y_star",
    ("a/cavity.csv", "OUT/cavity.csv|analytic cavity --geometry band"): "qk,qstar,Hc_over_H",
    ("b/cavity.csv", "OUT/cavity.csv|analytic cavity --geometry disc"): "Q_m3_per_s,Q_l_per_h,Hc_m,Hc_over_H",
}


def main():
    exe, src, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    tables = json.loads(subprocess.run([exe, "columns", "--json"], capture_output=True, text=True, check=True).stdout)

    def want(key):
        file, _, verb = key.partition("|")
        hits = [t for t in tables if t["file"] == file and (not verb or t["verb"] == verb)]
        assert len(hits) == 1, f"{key}: {len(hits)} dictionary tables"
        return [c["name"] for c in hits[0]["columns"]]

    for (rel, _), header in OLD.items():
        path = os.path.join(work, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(header + "\n" + ",".join("1" for _ in header.split(",")) + "\n")
    with open(os.path.join(work, "summary.json"), "w") as f:
        json.dump({"sigma0_pa": 1.0, "viscosity_pa_s": 2.0, "initial_porosity": 0.4, "peak_p_star": 1.1}, f)
    with open(os.path.join(work, "deposit", "summary.json"), "w") as f:
        json.dump({"N": 3, "porosity": 0.37, "porosity_note": "slab from one mean diameter above the bottom"}, f)
    tool = os.path.join(src, "tools", "rename_columns.py")
    subprocess.run([sys.executable, tool, work], check=True, capture_output=True)
    fails = 0
    for (rel, key), header in OLD.items():
        with open(os.path.join(work, rel)) as f:
            got = f.readline().strip().split(",")
            row = f.readline()
        if got != want(key) or row.count("1") != len(got):
            print(f"FAIL: {rel}: renamed header {got} != dictionary {want(key)} (or the values changed)")
            fails += 1
        else:
            print(f"ok: {rel} renamed onto the dictionary ({len(got)} columns)")
    sm = json.load(open(os.path.join(work, "summary.json")))
    if sm != {"sigma0_Pa": 1.0, "viscosity_Pa_s": 2.0, "initial_porosity_volume": 0.4, "peak_p_star": 1.1}:
        print(f"FAIL: summary.json keys {sorted(sm)}")
        fails += 1
    dep = json.load(open(os.path.join(work, "deposit", "summary.json")))
    if "porosity_volume" not in dep or "porosity" in dep:
        print(f"FAIL: deposit summary.json keys {sorted(dep)}")
        fails += 1
    again = subprocess.run([sys.executable, tool, work], check=True, capture_output=True, text=True).stdout
    if "0 file(s) renamed" not in again:
        print("FAIL: a second pass renamed again:\n" + again)
        fails += 1
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
