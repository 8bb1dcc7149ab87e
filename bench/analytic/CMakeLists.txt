# Benchmarks of the analytic module (owner fills in).
