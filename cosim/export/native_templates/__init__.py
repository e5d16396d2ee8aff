"""C templates of the native FMUs (package data read by `cosim.export.native_build`; no code)."""
