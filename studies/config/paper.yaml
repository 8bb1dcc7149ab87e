# The paper's study (Montellà et al. 2016) as sweeps. Every point is a base scenario plus
# overrides (`fluidize inject BASE --set KEY=VALUE`), never a copy; the point equal to its base
# (`base_value`) is run once and shared by every sweep that holds it. `set` applies to every
# point of a sweep. Paths are relative to studies/; `out` to the repository root.
#   snakemake -s studies/Snakefile -c 2            # every figure and report/REPORT.md
out: out/studies/paper
threads: 1            # OpenMP threads per point (docs/studies.md: 2 points x 1 thread here)
analytic_count: 50
wide_aperture: 0.9    # effective_stress_map_wide: this a* at q* = wide_zone_q_star
wide_zone_q_star: 0.00156
sweeps:
  # pressure_inc_dec, pressure_comparison and the field figures: the whole a* = 0.1 cycle.
  cycle:
    base: inject/study_cycle.toml
  # sensitivity_curves: monotonously increasing flux, a* = 0.1, viscosity and grain size.
  viscosity:
    base: inject/study_up.toml
    vary: fluid.viscosity
    base_value: 0.0183
    values: [1.0e-3, 5.0e-3, 2.0e-2]
  size:
    base: inject/study_up.toml
    vary: particles.diameter       # deposited anew (studies/deposit/paper.toml), box 32 D x 7 D
    deposit: deposit/paper.toml
    base_value: 0.0166
    values: [0.0207, 0.0248]
  # dimensionless_aperture_curves and DEM_diagram.
  aperture:
    base: inject/study_up.toml
    vary: injection.a_star
    base_value: 0.1
    values: [0.05, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
