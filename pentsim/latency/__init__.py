"""`pentsim latency`: what one instruction form costs on a CPU model, and how that compares
with a real chip's measurements.

`forms` reads an instruction form written as text (`ADD r32, r32`, `PMULLW mm, mm`,
`FADD st, st(i)`) and lists every form of the instruction table. `bench` builds the
microbenchmarks the InstLatX86 tool uses (a dependent chain for the latency L, independent
copies for the reciprocal throughput T), times them on a model with two unroll counts and
takes the difference, so the harness around them cancels. `instlat` reads a file in the
InstLatX86 format, turns each of its lines into such a benchmark (or an exclusion with its
reason) and compares. `command` is the CLI.
"""
