"""What a screenshot shows, by colour: the viewer's arm (orange), plant (green), fruit (red).

The colours are the viewer's (cukekin.view._viewer and _arm_geometry); under the
page's lighting they keep their hue, so pixels are classified by hue,
saturation and value. The panel, the grid and the background are white, grey
or blue, and count as none of them.
"""

from __future__ import annotations

import io

import numpy as np
from PIL import Image


def rgb(png: bytes) -> np.ndarray:
    """The screenshot as an array of shape (H, W, 3), 0..255."""
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.float64)


def masks(png: bytes) -> dict[str, np.ndarray]:
    """Boolean masks of the arm's, the plant's and the fruit's pixels."""
    image = rgb(png) / 255.0
    high, low = image.max(axis=-1), image.min(axis=-1)
    chroma = high - low
    saturation = np.where(high > 0, chroma / np.maximum(high, 1e-9), 0.0)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    safe = np.maximum(chroma, 1e-9)
    hue = (
        np.where(
            high == r,
            ((g - b) / safe) % 6.0,
            np.where(high == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0),
        )
        * 60.0
    )
    vivid = (saturation > 0.45) & (high > 0.25) & (chroma > 0.15)
    return {
        "arm": vivid & (hue >= 14.0) & (hue <= 45.0),
        "plant": vivid & (hue >= 90.0) & (hue <= 160.0),
        "fruit": vivid & ((hue <= 8.0) | (hue >= 345.0)),
    }


def counts(png: bytes) -> dict[str, int]:
    """How many of the screenshot's pixels are arm, plant and fruit."""
    return {name: int(mask.sum()) for name, mask in masks(png).items()}


MINIMUM = {"arm": 400, "plant": 400, "fruit": 30}
"""[px] What an 800 x 500 view of the demo scene shows at the least (it shows about
twice as much: the links are 40 mm thick, the fruit is a 60 mm ball)."""


def drawn(png: bytes) -> bool:
    """Whether the arm, the plant and the fruit are all on the screenshot."""
    found = counts(png)
    return all(found[name] >= least for name, least in MINIMUM.items())
