"""vffnull.app."""
