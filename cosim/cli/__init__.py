"""The `buzzsim` command line (`cosim.cli.main.main`): one typer group per room it drives, and
the console helpers they share.
May import every other room; nothing imports it.
"""
