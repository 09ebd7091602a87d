"""The exported page's playback clock: viser's 120 Hz interval, ticked by animation frames.

viser's embedded player advances its recording from
``setInterval(tick, 1000 / 120)``, and each tick re-renders the panel and,
when a recorded frame is due, the scene. A headless browser's virtual time
(``chromium --headless --virtual-time-budget``, DevTools'
``Emulation.setVirtualTimePolicy``) moves only from one timer to the next while
the page is idle, so every 8.3 ms of virtual time cost a tick's real work (a
drawn frame takes a fraction of a second in software WebGL): virtual time fell
ever further behind real time and never ran the budget out. Once
the budget is spent, Chromium's compositor waits for the renderer's clock
(virtual, then paused) to reach the next frame's deadline (real time), so a
page whose virtual clock lags draws no frame again and the screenshot never
comes.

:data:`FRAME_TICKER` runs before viser's client and serves exactly that
interval from ``requestAnimationFrame`` instead. The tick reads ``Date.now()``
as before, so playback keeps its speed; it comes once per displayed frame (the
display's rate, at most what a screen shows) rather than twice; and between
frames no timer is pending, so virtual time jumps ahead. Every other interval
is the browser's own.
"""

from __future__ import annotations

from .._errors import CukekinError

__all__ = ["FRAME_TICKER", "frame_ticked"]

# viser's PlaybackFromEmbedData tick. Its ids count down from -2**32: never the browser's own
# (positive 32-bit) ones, nor the -1 or 0 that code keeps for "no timer" (Mantine's colour
# scheme clears -1). clearInterval and clearTimeout stop it, as they stop an interval. A tick
# that throws does not stop the next one, as with setInterval.
FRAME_TICKER = (
    "<script>/* cukekin: viser's 120 Hz playback interval, ticked by animation frames */"
    "(()=>{const TICK=1e3/120,own=window.setInterval.bind(window),loops=new Map();"
    "let next=-(2**32);"
    "window.setInterval=function(handler,delay,...args){"
    'if(delay!==TICK||typeof handler!=="function")return own(handler,delay,...args);'
    "const id=next--;const step=()=>{if(!loops.has(id))return;"
    "loops.set(id,requestAnimationFrame(step));handler.apply(window,args)};"
    "loops.set(id,requestAnimationFrame(step));return id};"
    'for(const name of["clearInterval","clearTimeout"]){const clear=window[name].bind(window);'
    "window[name]=function(id){if(!loops.has(id))return clear(id);"
    "cancelAnimationFrame(loops.get(id));loops.delete(id)}}})();"
    "</script>"
)


def frame_ticked(html: str) -> str:
    """The page viser exported, with :data:`FRAME_TICKER` before its first script.

    Args:
        html: The page from viser's ``StateSerializer.as_html``.

    Returns:
        The page, its player ticked by animation frames.

    Raises:
        CukekinError: the page has no script (not a viser page: viser changed
            how it writes one, and the ticker would come after its client).
    """
    if FRAME_TICKER in html:
        return html
    first = html.find("<script")
    if first < 0:
        raise CukekinError(
            "viser's exported page has no <script>: this viser writes pages that cukekin "
            "does not know (install a viser that `pip install cukekin[view]` accepts)"
        )
    return html[:first] + FRAME_TICKER + html[first:]
