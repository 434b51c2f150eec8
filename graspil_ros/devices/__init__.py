"""Operator-side devices: codecs, transports and emulators (plain Python, no rclpy).

* :mod:`.cyberglove`, :mod:`.fob`, :mod:`.cybergrasp`: wire codecs, both directions, with
  incremental stream decoders that resynchronise on corrupt input and count what they drop.
* :mod:`.canmap`: the project's CAN mapping of the three devices (identifiers, scaling).
* :mod:`.transports`: serial (pyserial URL), CAN (python-can), replay of raw captures and of
  python-can logs, behind one interface; :mod:`.link` joins a transport to a device codec.
* :mod:`.capture`: the raw byte capture file format (timestamped chunks).
* :mod:`.emulators`: the three devices emulated on a pseudo-terminal or a CAN bus, driven by a
  scripted human reach-grasp-lift-hold motion (:mod:`.motion`).
"""
