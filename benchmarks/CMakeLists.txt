# Benchmarks: always side by side with the reference implementation, printing the ratio.
