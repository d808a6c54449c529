"""Studies: the thesis-specific work built on the framework, kept out of its core.

A *study* reproduces or extends one piece of the thesis with granflow: it may use the config,
the engine and the analysis helpers, but nothing in the framework core depends on it beyond
what a config names. Each module (or ``shear*`` family of modules) is one study, independent
of the others:

- :mod:`granflow.studies.shear` (with ``shear_data``, ``shear_locus``, ``shear_wall``,
  ``shear_stats``, ``shear_report``): the Jenike shear-cell and vibrated wall-shear analysis of
  thesis chapter 3 and appendix A (``granflow shear``);
- :mod:`granflow.studies.thesis_ch4`: the chapter 4 contact-law verification study
  (``granflow verify thesis-ch4``);
- :mod:`granflow.studies.hopper`: the chapter 5 flat-bottomed hopper with insert and baffle,
  the geometry behind ``geometry: {kind: hopper}`` in a config.

General-purpose pieces stay in the core: analytic solutions and force-law portraits in
:mod:`granflow.analysis`, polygons and particle generation in :mod:`granflow.geometry`.
"""
