"""Figures and reports: the paper's figures and sections recomputed, a simulation's or an
identification's report, the discriminant map, the torque-balance comparison. matplotlib is
imported only inside the functions that draw."""
