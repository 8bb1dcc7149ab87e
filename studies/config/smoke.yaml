# CI-size variant of the study workflow (ctest -L smoke): three tiny points of the aperture sweep
# on the 576-sphere smoke layer, their figures and the report, in a few seconds each.
#   snakemake -s studies/Snakefile -c 2 --configfile studies/config/smoke.yaml --config out=DIR
out: out/studies/smoke
threads: 1
analytic_count: 8
wide_aperture: 0.6
wide_zone_q_star: 0.0012
sweeps:
  aperture:
    base: inject/smoke.toml
    set:
      measure.snapshots: false
      output.vtk_levels: 0
    vary: injection.a_star
    base_value: 0.2
    values: [0.4, 0.6]
