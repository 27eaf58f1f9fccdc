"""`swaygen serve`: a playground page on 127.0.0.1 that rebuilds an effect on every edit.

The page (web/playground.html + playground.js) shows a source in an editor, draws the chosen
variant on a procedural grass patch or cloth through the manifest driver (web/manifest_driver.js,
the same driver the manifest test runs): its emitted GLSL ES 3.00 in WebGL2 and, where the
browser has WebGPU, its emitted WGSL beside it; and makes a slider of every parameter the
manifest declares. On each edit (debounced in the page) it POSTs the text to api/build; the server
compiles it in memory with the compiler API (glsl300es and wgsl only: what the page draws),
keeps the files of the last few builds in memory under build/<generation>/<effect>/<file>, and
answers with the diagnostics as `--format json` writes them. Nothing is written into out/.

Edits stay in the page until the Save button: api/save writes the text to the source file it
came from (only a source given on the command line, by its index), and only if it compiles, so a
broken edit never replaces a working file, and only if the file on disk is still the one the
page loaded (the page sends back its sha256: an edit made in another editor meanwhile gets 409,
not overwritten). A symlinked source's target (as resolved when the server started) is written;
a read-only one is refused; the file keeps its owner, mode and hard links (serve.saving).

Whom it trusts (docs/verify-serve-preview.md says the same for users): the one who started it.
The socket is bound to 127.0.0.1 only. Every URL starts with a random token (32 bytes) that only
the printed URL holds: another local user or process, or a web page, that does not know it gets
403 before anything is read. A request whose Host is not 127.0.0.1/localhost at this port (one
Host header only) is refused (DNS rebinding); a POST must be application/json with no foreign
Origin (a cross-site form cannot send one). URLs name fixed routes or in-memory build files,
never paths on disk. Connections, bodies, request times and builds are bounded (serve.server).
"""

from swaygen.serve.playground import Build, Playground, SaveRefused
from swaygen.serve.server import DEFAULT_PORT, HOST, make_server, serve

__all__ = ["DEFAULT_PORT", "HOST", "Build", "Playground", "SaveRefused", "make_server", "serve"]
