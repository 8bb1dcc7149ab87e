# Benchmarks of the dem module (owner fills in).
