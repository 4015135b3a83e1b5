"""What every room stands on and none of them is about: compiled integrators kept on disk,
atomic file output, progress on stderr. It imports no other room."""
