"""General-purpose analysis: analytic solutions of the contact laws (:mod:`~granflow.analysis.analytic`,
used by config check expressions) and force-law portraits (:mod:`~granflow.analysis.portrait`).
The thesis-specific studies (shear analysis, chapter 4) live in :mod:`granflow.studies`."""
