"""`softwave-cad build`: stages that each write their files into one atomic output folder."""
