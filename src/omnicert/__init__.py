"""omnicert: stability certificates for the ETEDPOF tracking controller of a (3,0) robot.

See README.md for the command line; the library entry points are
:func:`omnicert.load.load_spec` and :func:`omnicert.pipeline.check`.
"""

__version__ = "0.1.0"
