"""Encoder recordings: the files a rig writes, read guarded (kind, size, time), the formats
``planetias record`` writes, the recorder that simulates one, and the files beside them (line
errors, encoder calibration, the IAS file)."""
