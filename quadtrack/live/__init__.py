"""Watching a run: the live view of ``quadtrack run --live``, the replay of ``quadtrack view``
and the self-contained ``report.html`` of a mission run.

* :mod:`.launch`: the server process of a live run and the replay's server;
* :mod:`.server`: the server process (uvicorn) and the feed it reads;
* :mod:`.app`: the web application (Starlette): the page, the run's files, the WebSocket;
* :mod:`.hub`: what is served and to whom (decimation, rendering of the camera's images);
* :mod:`.history`: the bounded rows; :mod:`.mission`: the truths and the mission's columns;
* :mod:`.camera`: the rendered camera image; :mod:`.replay`: a finished run as a source;
* :mod:`.report`: ``report.html``;
* ``static/``: the page, its scripts and styles, and uPlot (``static/vendor``, MIT).
"""
