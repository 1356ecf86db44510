"""vffnull.control."""
