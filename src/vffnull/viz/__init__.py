"""vffnull.viz."""
