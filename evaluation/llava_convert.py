"""Convert an original-LLaVA checkpoint (``LlavaLlamaForCausalLM``, the layout AHA trains) to llava-hf.

The original layout keeps the Llama weights under ``model.*`` and ``lm_head``, the projector under
``model.mm_projector.{0,2}`` (``mlp2x_gelu``), and usually not the CLIP tower (it is named by
``mm_vision_tower`` in config.json and loaded separately: pass its folder as ``clip_dir``). Its
tokenizer has no ``<image>`` token (LLaVA splices features at index -200): we add ``<image>`` (and
``<pad>`` when missing) and give their new embedding rows the mean of the old rows, as the
transformers conversion script does. The result is a folder that ``llava:DIR`` loads: model,
tokenizer and a processor with the settings of :mod:`evaluation.predictors.llava`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from evaluation.items import EvaluationError

__all__ = ["convert_llava", "load_original_state"]

_LLAMA_KEYS = ("vocab_size", "hidden_size", "intermediate_size", "num_hidden_layers", "num_attention_heads",
               "num_key_value_heads", "max_position_embeddings", "rms_norm_eps", "rope_theta", "hidden_act",
               "bos_token_id", "eos_token_id", "pad_token_id", "tie_word_embeddings", "attention_bias",
               "rope_scaling", "head_dim")


def load_original_state(src: Path) -> dict[str, Any]:
    """All tensors of a checkpoint folder (``*.safetensors`` or ``pytorch_model*.bin``)."""
    import torch

    state: dict[str, Any] = {}
    files = sorted(src.glob("*.safetensors"))
    if files:
        from safetensors.torch import load_file

        for f in files:
            state.update(load_file(str(f)))
        return state
    files = sorted(src.glob("pytorch_model*.bin"))
    if not files:
        raise EvaluationError(f"{src}: no *.safetensors or pytorch_model*.bin weights")
    for f in files:
        state.update(torch.load(f, map_location="cpu", weights_only=True))
    return state


def _grow(rows: Any, new_size: int) -> Any:
    import torch

    if rows.shape[0] >= new_size:
        return rows
    mean = rows.float().mean(dim=0, keepdim=True).to(rows.dtype)
    return torch.cat([rows, mean.expand(new_size - rows.shape[0], -1)], dim=0)


def convert_llava(src: str | Path, clip_dir: str | Path, out: str | Path) -> dict[str, Any]:
    """Convert ``src`` (original LLaVA) + ``clip_dir`` (CLIP vision tower) into a llava-hf folder ``out``.

    Returns:
        A summary: tensors converted, vocabulary sizes, image size, feature layer and strategy.

    Raises:
        EvaluationError: a folder or file is missing, the projector is not ``mlp2x_gelu``, or a
            weight is missing or left over (the message names it).
    """
    import torch
    from transformers import (
        AutoTokenizer,
        CLIPVisionConfig,
        CLIPVisionModel,
        LlamaConfig,
        LlavaConfig,
        LlavaForConditionalGeneration,
        LlavaProcessor,
    )
    from transformers.models.llava.image_processing_pil_llava import LlavaImageProcessorPil

    src, clip_dir, out = Path(src), Path(clip_dir), Path(out)
    for folder in (src, clip_dir):
        if not (folder / "config.json").is_file():
            raise EvaluationError(f"{folder}: no config.json")
    cfg = json.loads((src / "config.json").read_text(encoding="utf-8"))
    projector = cfg.get("mm_projector_type", "mlp2x_gelu")
    if projector != "mlp2x_gelu":
        raise EvaluationError(f"{src}/config.json: mm_projector_type {projector!r} is not supported (only mlp2x_gelu)")
    state = load_original_state(src)
    tokenizer = AutoTokenizer.from_pretrained(src, local_files_only=True, use_fast=True)
    added = []
    if "<image>" not in tokenizer.get_vocab():
        tokenizer.add_special_tokens({"additional_special_tokens": ["<image>"]})
        added.append("<image>")
    if tokenizer.pad_token is None:
        tokenizer.add_special_tokens({"pad_token": "<pad>"})
        added.append("<pad>")
    vocab = len(tokenizer)
    text = LlamaConfig(**{k: cfg[k] for k in _LLAMA_KEYS if k in cfg})
    text.vocab_size = max(vocab, int(cfg.get("vocab_size", vocab)))
    text.pad_token_id = tokenizer.pad_token_id
    clip = CLIPVisionModel.from_pretrained(clip_dir, local_files_only=True)
    vision: CLIPVisionConfig = clip.config
    strategy = "default" if cfg.get("mm_vision_select_feature", "patch") == "patch" else "full"
    config = LlavaConfig(
        vision_config=vision, text_config=text, image_token_index=tokenizer.convert_tokens_to_ids("<image>"),
        image_seq_length=(vision.image_size // vision.patch_size) ** 2,
        vision_feature_layer=int(cfg.get("mm_vision_select_layer", -2)), vision_feature_select_strategy=strategy,
        projector_hidden_act="gelu",
    )
    model = LlavaForConditionalGeneration(config).eval()
    target = model.state_dict()
    new: dict[str, Any] = {}
    for key, tensor in state.items():
        if key.startswith("model.vision_tower."):
            continue  # the tower comes from clip_dir
        if key.startswith("model.mm_projector."):
            index, _, param = key.removeprefix("model.mm_projector.").partition(".")
            name = {"0": "linear_1", "2": "linear_2"}.get(index)
            if name is None:
                raise EvaluationError(f"{src}: unexpected projector weight {key}")
            new[f"model.multi_modal_projector.{name}.{param}"] = tensor
        elif key.startswith("model."):
            new["model.language_model." + key.removeprefix("model.")] = tensor
        elif key == "lm_head.weight":
            new[key] = tensor
        else:
            raise EvaluationError(f"{src}: unexpected weight {key}")
    for key in ("model.language_model.embed_tokens.weight", "lm_head.weight"):
        if key in new:
            new[key] = _grow(new[key], text.vocab_size)
    tower_prefix = "model.vision_tower."
    tower_keys = {k.removeprefix(tower_prefix) for k in target if k.startswith(tower_prefix)}
    for key, tensor in clip.state_dict().items():
        for candidate in (key, key.removeprefix("vision_model.")):
            if candidate in tower_keys:
                new[tower_prefix + candidate] = tensor
                break
    missing = sorted(k for k in target if k not in new and not (k == "lm_head.weight" and text.tie_word_embeddings))
    unexpected = sorted(k for k in new if k not in target)
    if missing or unexpected:
        raise EvaluationError(f"conversion of {src}: missing weights {missing[:5]}, unexpected {unexpected[:5]}")
    with torch.no_grad():
        model.load_state_dict(new, strict=False)
    size = vision.image_size
    processor = LlavaProcessor(
        image_processor=LlavaImageProcessorPil(size={"shortest_edge": size}, crop_size={"height": size, "width": size},
                                               do_pad=True),
        tokenizer=tokenizer, patch_size=vision.patch_size, vision_feature_select_strategy=strategy,
        num_additional_image_tokens=1,
    )
    out.mkdir(parents=True, exist_ok=True)
    model.save_pretrained(out)
    processor.save_pretrained(out)
    return {"out": str(out), "tensors": len(new), "vocab_size": text.vocab_size, "added_tokens": added,
            "image_size": size, "vision_feature_layer": config.vision_feature_layer, "strategy": strategy}
