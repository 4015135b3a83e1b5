"""A scenario: the YAML file's schema, its loading into frozen SI dataclasses, overrides.

Beside it, in rooms of their own: :mod:`.recordings` (encoder recordings on disk, their
readers and writers, and the recorder that simulates one), :mod:`.pulses` (from a recording's
edges to a checked IAS), :mod:`.reports` (figures and reports), :mod:`.batch` (many
recordings or a sweep on a cluster).
"""
