"""vffnull.dynamics."""
