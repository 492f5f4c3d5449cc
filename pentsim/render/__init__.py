"""Images from the texture kernels: decoding, PNG files, metrics, lighting, `pentsim render`.

`command` (the CLI subcommand) is the only module here that runs the simulator, through
`pentsim.kernels.harness`; the others are numpy.
"""
