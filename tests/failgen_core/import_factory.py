"""Tiny LLaVA sources for the importer tests: images of several formats and sizes, items good and bad."""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from PIL import Image


def image_bytes(size: tuple[int, int], colour: tuple[int, int, int], fmt: str) -> bytes:
    """An image of ``size`` in ``fmt`` (PNG / JPEG) with a stripe, so thumbnails are not blank."""
    img = Image.new("RGB", size, colour)
    for x in range(0, size[0], max(1, size[0] // 8)):
        for y in range(size[1]):
            img.putpixel((x, y), (255, 255, 255))
    buf = io.BytesIO()
    img.save(buf, format=fmt)
    return buf.getvalue()


def turns(question: str, answer: str | None, *more: tuple[str, str]) -> list[dict[str, str]]:
    """A conversation: human question (with the image token), gpt answer, then extra turns."""
    out = [{"from": "human", "value": f"<image>\n{question}"}]
    if answer is not None:
        out.append({"from": "gpt", "value": answer})
    out += [{"from": role, "value": value} for role, value in more]
    return out


@dataclass
class LlavaSource:
    """A LLaVA file being built: images written under ``images``, items appended in order."""

    folder: Path
    items: list[dict[str, Any]] = field(default_factory=list)

    @property
    def images(self) -> Path:
        return self.folder / "images"

    @property
    def json_path(self) -> Path:
        return self.folder / "data.json"

    def image(self, name: str, size: tuple[int, int] = (96, 48), colour: tuple[int, int, int] = (200, 40, 40),
              fmt: str = "PNG") -> str:
        path = self.images / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(image_bytes(size, colour, fmt))
        return name

    def add(self, item_id: Any, image: Any, conversations: Any, **extra: Any) -> int:
        item = {"id": item_id, "image": image, "conversations": conversations, **extra}
        if item_id is None:
            del item["id"]
        self.items.append(item)
        return len(self.items) - 1

    def write(self, *, raw_replacements: dict[str, bytes] | None = None) -> Path:
        """Write the JSON list; ``raw_replacements`` swaps placeholder text for raw bytes (non-UTF-8 tests)."""
        data = json.dumps(self.items, indent=1, ensure_ascii=False).encode("utf-8")
        for placeholder, raw in (raw_replacements or {}).items():
            data = data.replace(placeholder.encode(), raw)
        self.json_path.write_bytes(data)
        return self.json_path


def good_source(folder: Path) -> LlavaSource:
    """Five well-formed items: JPEG and PNG, a 12,000-px-wide grid, yes/no answers in several spellings."""
    src = LlavaSource(folder)
    src.add("a1", src.image("ep1_0.jpg", colour=(10, 120, 200), fmt="JPEG"),
            turns("Did the robot grasp the red cube?", "Yes, the gripper closed on the red cube."))
    src.add("a2", src.image("ep1_1.png"),
            turns("Did the robot lift the red cube?", "No, the red cube slipped out of the gripper."))
    src.add("b1", src.image("ep2_0.png", colour=(30, 200, 30)),
            turns("Did the robot open the drawer?", "no the gripper never closed on the handle"))
    src.add(7, src.image("wide/ep3_0.png", size=(12_000, 120), colour=(90, 90, 90)),
            turns("Did the robot stack the blocks?", "NO, something went wrong."))
    src.add("c1", src.image("ep4_0.JPG", size=(300, 200), fmt="JPEG"),
            turns("Did the robot push the button?", "yes."))
    return src
