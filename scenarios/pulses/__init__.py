"""From a recording's edge times to a checked pulse train and its IAS (the signal processing
``ias``, ``diagnose`` and ``identify`` share), and the encoder calibration's correction."""
