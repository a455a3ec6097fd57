"""The explorer: an interactive app (``morphowound explore``) and a shareable HTML
report of a saved run (``morphowound report RUN.nc``), both on Bokeh.

* :mod:`.core` - the logic, plain functions (controls from the parameter metadata,
  settings -> parameters, protocol, command line; a run -> what the plots draw);
* :mod:`.views` - the Bokeh plots shared by the app and the report;
* :mod:`.app` - the Bokeh server app (:func:`~.app.serve`);
* :mod:`.report` - the self-contained HTML report (:func:`~.report.write_report`).

Importing this package imports neither Bokeh nor a server (docs/explorer.md).
"""

from __future__ import annotations
