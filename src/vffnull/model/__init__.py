"""vffnull.model."""
