"""vffnull.sim."""
