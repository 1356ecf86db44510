"""vffnull.bench.command."""
