"""`python -m cosim` runs the buzzsim CLI."""

from cosim.cli.main import main

main()
