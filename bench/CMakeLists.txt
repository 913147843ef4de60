# Benchmarks: Google Benchmark on the peer workload (see bench/README.md).
