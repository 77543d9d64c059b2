"""What is built on the library: study, scenarios, plots, sweeps, benchmarks, viewer, CLI.

The paper's study, the spatial-arm scenarios, plots, sweeps, benchmarks,
the MeshCat viewer and the ``hic`` command line.

The top layer: nothing in :mod:`hic.model`, :mod:`hic.control`,
:mod:`hic.trajectory`, :mod:`hic.logs` or :mod:`hic.sim` imports it. Its
modules are imported on use (``import hic.apps.study``).
"""
