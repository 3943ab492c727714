"""The graphical map editor: a local web page (``ark edit MAP``) that draws and saves world files.

``ark.editor.api`` holds the HTTP-free logic (load, validate exactly as ``ark check``, atomic save with a
``.bak``, plan); ``ark.editor.server`` serves it and the page in ``static/`` on 127.0.0.1.
"""

from __future__ import annotations
