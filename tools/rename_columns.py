#!/usr/bin/env python3
"""Renames the column headers (and summary.json keys) of fluidize outputs written before the
output names carried their units (CHANGELOG.md, docs/outputs.md). Only the header row of each
CSV and the keys of summary.json change; the values are left as written.

Usage:
    /usr/bin/python3 tools/rename_columns.py DIR [DIR ...] [--dry-run]

Each DIR is searched recursively for levels.csv, series.csv (inject or deposit), measure.csv,
fields_*.csv, diagram.csv, cavity.csv (and *_cavity.csv) and summary.json. A file already renamed
is left alone. Files are rewritten through a temporary file and a rename.
"""
import json
import os
import sys

LEVELS = {"Q": "Q_m3_per_s", "p_inlet_pa": "p_inlet_Pa", "height": "height_m", "porosity": "porosity_volume",
          "cavity_height": "cavity_ratio", "cavity_height_motion": "cavity_ratio_motion"}
SERIES = {"Q": "Q_m3_per_s", "p_inlet_pa": "p_inlet_Pa", "height": "height_m", "kinetic_energy_j": "kinetic_energy_J",
          "column_peak_height": "column_peak_height_m", "column_peak_porosity": "column_peak_porosity_volume"}
DEPOSIT_SERIES = {"kinetic_J": "kinetic_energy_J", "kinetic_translation_J": "kinetic_energy_translation_J"}
MEASURE = {"p_fluctuation": "p_star_fluctuation", "height": "height_m", "porosity": "porosity_volume",
           "porosity_bulk": "porosity_laguerre_bulk", "cavity_height": "cavity_ratio",
           "column_peak_height": "column_peak_height_m", "column_peak_porosity": "column_peak_porosity_volume",
           "cavity_analytic": "cavity_ratio_analytic", "cavity_analytic_k0": "cavity_ratio_analytic_k0",
           "cavity_height_motion": "cavity_ratio_motion"}
FIELDS = {"x": "x_m", "y": "y_m", "porosity": "porosity_coarse", "sigma_xx": "sigma_xx_Pa", "sigma_yy": "sigma_yy_Pa",
          "sigma_zz": "sigma_zz_Pa", "sigma_xy": "sigma_xy_Pa", "sigma_yy_mean": "sigma_yy_mean_Pa",
          "velocity_x": "velocity_x_m_per_s", "velocity_y": "velocity_y_m_per_s", "speed": "speed_m_per_s",
          "pressure": "pressure_Pa", "sigma_yy_slab": "sigma_yy_slab_Pa", "speed_slab": "speed_slab_m_per_s",
          "porosity_slab": "porosity_coarse_slab"}
CAVITY = {"qk": "qk_star", "qstar": "q_star", "Hc_over_H": "cavity_ratio", "Hc_m": "cavity_height_m"}
DIAGRAM = {"cavity_qk": "cavity_qk_star", "chimney_qk": "chimney_qk_star", "cavity_qstar": "cavity_q_star",
           "chimney_qstar": "chimney_q_star"}
SUMMARY = {"sigma0_pa": "sigma0_Pa", "viscosity_pa_s": "viscosity_Pa_s", "initial_porosity": "initial_porosity_volume",
           "final_porosity": "final_porosity_volume"}
# deposit's summary.json (told by its porosity_note about the slab): porosity -> porosity_volume
DEPOSIT_SUMMARY = {"porosity": "porosity_volume"}


def table_of(path):
    """The rename map of a CSV by its name; deposit and inject series.csv are told apart by header."""
    b = os.path.basename(path)
    if b == "levels.csv":
        return LEVELS
    if b == "measure.csv":
        return MEASURE
    if b.startswith("fields_") and b.endswith(".csv"):
        return FIELDS
    if b == "cavity.csv" or b.endswith("_cavity.csv"):
        return CAVITY
    if b == "diagram.csv":
        return DIAGRAM
    if b == "series.csv":
        with open(path) as f:
            head = f.readline()
        return DEPOSIT_SERIES if head.startswith("phase,") else SERIES
    return None


def write(path, text, dry):
    if dry:
        return
    tmp = path + ".renaming"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def rename_csv(path, names, dry):
    with open(path) as f:
        text = f.read()
    first, _, rest = text.partition("\n")
    if first.startswith("#"):
        return False
    old = first.split(",")
    new = [names.get(c, c) for c in old]
    if new == old:
        return False
    print(f"{path}: " + ", ".join(f"{a} -> {b}" for a, b in zip(old, new) if a != b))
    write(path, ",".join(new) + "\n" + rest, dry)
    return True


def rename_summary(path, dry):
    with open(path) as f:
        j = json.load(f)
    names = dict(SUMMARY)
    if isinstance(j, dict) and "slab" in str(j.get("porosity_note", "")):
        names.update(DEPOSIT_SUMMARY)
    if not isinstance(j, dict) or not any(k in j for k in names):
        return False
    out = {names.get(k, k): v for k, v in j.items()}
    print(f"{path}: " + ", ".join(f"{k} -> {names[k]}" for k in j if k in names))
    write(path, json.dumps(out, indent=2) + "\n", dry)
    return True


def main(argv):
    if not argv or "-h" in argv or "--help" in argv:
        print(__doc__)
        return 0 if argv else 2
    dry = "--dry-run" in argv
    dirs = [a for a in argv if a != "--dry-run"]
    changed = 0
    for d in dirs:
        if not os.path.isdir(d):
            print(f"rename_columns.py: {d}: not a directory", file=sys.stderr)
            return 2
        for root, _, files in os.walk(d):
            for name in sorted(files):
                path = os.path.join(root, name)
                if name == "summary.json":
                    changed += rename_summary(path, dry)
                elif name.endswith(".csv"):
                    names = table_of(path)
                    if names:
                        changed += rename_csv(path, names, dry)
    print(f"{changed} file(s) {'would be ' if dry else ''}renamed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
