"""vffnull.obstacles.obstacle."""
