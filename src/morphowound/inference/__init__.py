"""Inference: what the data say about the parameters, and which experiment says more.

* :mod:`.sensitivity` - global sensitivity (Sobol' indices, Morris screening, SALib) of
  the outputs over parameter ranges;
* :mod:`.calibration` - fits to measured wound radii or areas, with profile-likelihood
  intervals (:func:`.calibration.fit`);
* :mod:`.bayes` - posterior calibration with emcee's ensemble sampler: posterior
  intervals, R-hat and ESS, the posterior predictive band, PSIS-LOO
  (:func:`.bayes.posterior`);
* :mod:`.comparison` - model comparison of strain energies, growth laws and free sets by
  AIC, BIC and PSIS-LOO (:func:`.comparison.compare`);
* :mod:`.identifiability` - the identifiability study of growth against contraction on
  synthetic data (:func:`.identifiability.identifiability_study`);
* :mod:`.experiment_design` - rating rewounding cuts by the information they add
  (:func:`.experiment_design.design_experiment`).

Each sends its runs to ``executor`` when given (any :class:`concurrent.futures.Executor`:
a process pool, Dask's ``Client.get_executor()``), else to threads of this process
(``workers``). The paper's own studies (Figs 3-16) are :mod:`morphowound.analyses`; the
plots and the written reports are :mod:`morphowound.figures`.
"""

from __future__ import annotations
