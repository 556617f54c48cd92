"""The dampviz Dash dashboard (the only part of dampviz that imports dash and plotly).

Modules: :mod:`ids` (component ids), :mod:`layout`, :mod:`figures` (result objects -> figures),
:mod:`callbacks`, :mod:`state` (dcc.Store contents), :mod:`cache` (server-side upload cache).
Build the app with ``app.create_app()`` at the repository root.
"""
