"""Holdfast from Python: its messages and services (``holdfast.messages``, generated from the
Rust definitions), iceoryx2 access to a run (``holdfast.ipc``), external controller stages
(``holdfast.stage``) and a running set from a script or notebook (``holdfast.live``).

``holdfast.messages`` needs only ``ctypes``; the other modules need ``iceoryx2`` (0.10.0).
"""

__version__ = "0.1.0"
