"""Benchmarks of RH_HandCtrlWrapper: 1 kHz timing, onExecute cost, port latency, CPU and
memory, throughput limit -- on the project's runtime and on OpenRTM-aist-Python, against a
bare Python loop. Not tests: run them with ``python -m bench`` (``make bench``); results in
``docs/benchmarks.md``."""
