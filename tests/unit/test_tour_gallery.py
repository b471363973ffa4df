"""The tour's gallery: every frame in order with its caption, as PNG or (small enough to commit) JPEG."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from game.tour.record import TourRecord


def test_the_gallery_captions_every_frame_in_order(tmp_path: Path) -> None:
    for jpeg, ext in ((False, "png"), (True, "jpg")):
        out = tmp_path / ext
        record = TourRecord(out=out, size=(16, 8), jpeg=jpeg)
        frame = np.full((8, 16, 3), 120, np.uint8)
        record.snap(frame, "play-give-up-hold")
        record.snap(frame, "stages-stonehenge-2p")
        assert record.pngs == [f"0000-play-give-up-hold.{ext}", f"0001-stages-stonehenge-2p.{ext}"]
        assert Image.open(out / record.pngs[1]).size == (16, 8)
        page = record.gallery()
        assert page.index("play: give up hold") < page.index("stages: stonehenge 2p")
        assert page.count("<figure>") == 2 and f'src="0001-stages-stonehenge-2p.{ext}"' in page
