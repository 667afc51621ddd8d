"""``llava:DIR``: transformers' LLaVA on a local llava-hf checkpoint folder; batched greedy decoding.

Processor settings (transformers 5.x): ``num_additional_image_tokens=1`` (the CLS token
of the vision tower, else 575 vs 576 image tokens) and ``do_pad=True`` (a wide grid is padded to a
square, not centre-cropped, so the outer keyframe columns stay in view); left padding for batches.
A question that already starts with ``<image>\\n`` has it stripped before the prompt adds the image.
CUDA when available (bf16 where the GPU supports it), else CPU in float32. Nothing is downloaded:
the folder must hold the model, tokenizer and processor files.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from evaluation.items import EvalItem, EvaluationError
from evaluation.parsing import AnswerParser, parse_label
from evaluation.predictors.base import PredictOutcome
from failgen_core.grid import ensure_grid_file
from store.predictions import PredictionRecord

__all__ = ["DEFAULT_PROMPT", "LlavaPredictor", "build_prompt"]

# LLaVA-1.5's conversation format (the one AHA's training code uses: conv_vicuna_v1 style).
DEFAULT_PROMPT = "USER: <image>\n{question} ASSISTANT:"


def build_prompt(question: str, template: str = DEFAULT_PROMPT) -> str:
    """The model prompt of a question; a leading ``<image>`` token in the question is removed first."""
    q = question.strip()
    while q.startswith("<image>"):
        q = q.removeprefix("<image>").lstrip("\n").lstrip()
    return template.format(question=q)


class LlavaPredictor:
    """Greedy answers of a llava-hf checkpoint."""

    def __init__(
        self, path: str | Path, *, parser: AnswerParser | None = None, device: str | None = None,
        dtype: str | None = None, batch_size: int = 4, max_new_tokens: int = 96, prompt: str = DEFAULT_PROMPT,
    ) -> None:
        import torch
        from transformers import AutoProcessor, LlavaForConditionalGeneration

        self.path = Path(path)
        self.spec = f"llava:{path}"
        if not (self.path / "config.json").is_file():
            raise EvaluationError(f"{self.path} is not a llava-hf checkpoint folder (no config.json); "
                                  "convert an original LLaVA checkpoint with convert-llava first")
        if batch_size < 1:
            raise EvaluationError(f"batch size must be >= 1, got {batch_size}")
        self.device = device or ("cuda" if torch.cuda.is_available() else "cpu")
        if dtype is None:
            dtype = "bfloat16" if self.device.startswith("cuda") and torch.cuda.is_bf16_supported() else "float32"
        self.dtype = getattr(torch, dtype)
        self.batch_size = batch_size
        self.max_new_tokens = max_new_tokens
        self.prompt = prompt
        self.parser = parser or AnswerParser()
        try:
            self.processor = AutoProcessor.from_pretrained(self.path, local_files_only=True)
            self.model = LlavaForConditionalGeneration.from_pretrained(
                self.path, dtype=self.dtype, local_files_only=True
            ).to(self.device).eval()
        except (OSError, ValueError) as exc:
            raise EvaluationError(f"cannot load llava-hf checkpoint {self.path}: {exc}") from None
        self.processor.num_additional_image_tokens = 1
        if hasattr(self.processor.image_processor, "do_pad"):
            self.processor.image_processor.do_pad = True
        self.processor.tokenizer.padding_side = "left"
        if self.processor.tokenizer.pad_token is None:
            self.processor.tokenizer.pad_token = self.processor.tokenizer.eos_token

    def identity(self) -> tuple[str, dict[str, Any]]:
        """The checkpoint folder and a digest of its config; decoding settings."""
        config = (self.path / "config.json").read_bytes()
        return f"llava-hf {self.path.name} config-sha256:{hashlib.sha256(config).hexdigest()[:16]}", {
            "path": str(self.path.resolve()), "device": self.device, "dtype": str(self.dtype).removeprefix("torch."),
            "batch_size": self.batch_size, "max_new_tokens": self.max_new_tokens, "greedy": True,
            "prompt": self.prompt, "num_additional_image_tokens": 1, "do_pad": True,
            "architecture": json.loads(config).get("architectures"),
        }

    def generate(self, questions: Sequence[str], images: Sequence[Any]) -> list[str]:
        """Greedy answers for (question, PIL image) pairs, one batch."""
        import torch

        prompts = [build_prompt(q, self.prompt) for q in questions]
        inputs = self.processor(images=list(images), text=prompts, return_tensors="pt", padding=True)
        inputs = {k: (v.to(self.device, self.dtype) if k == "pixel_values" else v.to(self.device))
                  for k, v in inputs.items()}
        with torch.inference_mode():
            out = self.model.generate(**inputs, max_new_tokens=self.max_new_tokens, do_sample=False,
                                      pad_token_id=self.processor.tokenizer.pad_token_id)
        new = out[:, inputs["input_ids"].shape[1]:]
        return [t.strip() for t in self.processor.tokenizer.batch_decode(new, skip_special_tokens=True)]

    def predict(self, items: Sequence[EvalItem], *, progress: bool = False) -> PredictOutcome:
        """Answer the items in batches; an unreadable grid is reported and skipped."""
        from PIL import Image

        predictions: list[PredictionRecord] = []
        problems: list[str] = []
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(items), desc="llava", unit="item")
        for start in range(0, len(items), self.batch_size):
            batch, images = [], []
            for item in items[start : start + self.batch_size]:
                try:
                    with Image.open(ensure_grid_file(item.image_path)) as img:
                        images.append(img.convert("RGB"))
                    batch.append(item)
                except OSError as exc:
                    problems.append(f"QA {item.qa_id}: cannot read {item.image_path}: {exc}")
            if batch:
                for item, text in zip(batch, self.generate([it.question for it in batch], images), strict=True):
                    predictions.append(PredictionRecord(item.qa_id, text, parse_label(text),
                                                        self.parser.failure_type(text)))
            if bar is not None:
                bar.update(len(items[start : start + self.batch_size]))
        if bar is not None:
            bar.close()
        return PredictOutcome(predictions=predictions, problems=problems,
                              counts={"answered": len(predictions), "failed": len(problems)})
