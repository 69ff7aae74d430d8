"""Navigation: path following with recoveries, the grid planner, pure pursuit."""
