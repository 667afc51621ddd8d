"""The LLaVA predictor and converter on a tiny random model built offline (no weights committed)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from evaluation.predictors.llava import build_prompt
from tests.evaluation.tiny_llava import build_tiny_llava, build_tokenizer

torch = pytest.importorskip("torch")


def _export_original(hf_dir: Path, src: Path, clip_dir: Path) -> None:
    """Write ``hf_dir``'s model in the original LLaVA layout (+ its CLIP tower separately)."""
    from safetensors.torch import save_file
    from transformers import CLIPVisionModel, LlavaForConditionalGeneration

    model = LlavaForConditionalGeneration.from_pretrained(hf_dir)
    base = build_tokenizer(extra_special=())
    vocab = len(base)
    state = {}
    for key, t in model.state_dict().items():
        if key.startswith("model.language_model."):
            k = "model." + key.removeprefix("model.language_model.")
            state[k] = t[:vocab].clone() if k == "model.embed_tokens.weight" else t.clone()
        elif key.startswith("model.multi_modal_projector."):
            name, _, p = key.removeprefix("model.multi_modal_projector.").partition(".")
            state[f"model.mm_projector.{ {'linear_1': 0, 'linear_2': 2}[name] }.{p}"] = t.clone()
        elif key == "lm_head.weight":
            state[key] = t[:vocab].clone()
    src.mkdir(parents=True)
    save_file(state, str(src / "model.safetensors"))
    text = model.config.text_config
    cfg = {"architectures": ["LlavaLlamaForCausalLM"], "model_type": "llava_llama", "vocab_size": vocab,
           "hidden_size": text.hidden_size, "intermediate_size": text.intermediate_size,
           "num_hidden_layers": text.num_hidden_layers, "num_attention_heads": text.num_attention_heads,
           "num_key_value_heads": text.num_key_value_heads, "max_position_embeddings": text.max_position_embeddings,
           "rms_norm_eps": text.rms_norm_eps, "bos_token_id": base.bos_token_id, "eos_token_id": base.eos_token_id,
           "mm_projector_type": "mlp2x_gelu", "mm_vision_select_layer": -2, "mm_vision_select_feature": "patch",
           "mm_vision_tower": "clip-tiny", "mm_hidden_size": model.config.vision_config.hidden_size}
    (src / "config.json").write_text(json.dumps(cfg))
    base.save_pretrained(src)
    tower = CLIPVisionModel(model.config.vision_config)
    tower.load_state_dict({k.removeprefix("model.vision_tower."): v for k, v in model.state_dict().items()
                                        if k.startswith("model.vision_tower.")})
    tower.save_pretrained(clip_dir)


@pytest.fixture(scope="module")
def tiny_hf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = build_tiny_llava(tmp_path_factory.mktemp("llava") / "hf")
    # Give the two added tokens' rows the mean of the others, as the converter does, so logits compare exactly.
    from transformers import LlavaForConditionalGeneration

    model = LlavaForConditionalGeneration.from_pretrained(out)
    vocab = len(build_tokenizer(extra_special=()))
    with torch.no_grad():
        for w in (model.get_input_embeddings().weight, model.lm_head.weight):
            w[vocab:] = w[:vocab].mean(0, keepdim=True)
    model.save_pretrained(out)
    return out


def test_prompt_strips_image_token() -> None:
    assert build_prompt("<image>\nDid it work?") == "USER: <image>\nDid it work? ASSISTANT:"
    assert build_prompt("Did it work?").count("<image>") == 1


def test_convert_round_trip_equal_logits(tiny_hf: Path, tmp_path: Path) -> None:
    from PIL import Image
    from transformers import AutoProcessor, LlavaForConditionalGeneration

    from evaluation.llava_convert import convert_llava
    from explorer.cli import main

    src, clip_dir, out = tmp_path / "orig", tmp_path / "clip", tmp_path / "converted"
    _export_original(tiny_hf, src, clip_dir)
    assert main(["convert-llava", str(src), str(clip_dir), str(out)]) == 0
    ref = LlavaForConditionalGeneration.from_pretrained(tiny_hf).eval()
    conv = LlavaForConditionalGeneration.from_pretrained(out).eval()
    proc = AutoProcessor.from_pretrained(out)
    proc.num_additional_image_tokens = 1
    image = Image.new("RGB", (70, 24), (30, 160, 90))  # wide, like a grid: padded, not cropped
    inputs = proc(images=[image], text=[build_prompt("Did the robot pick up the red block?")], return_tensors="pt")
    with torch.no_grad():
        a = ref(**inputs).logits
        b = conv(**inputs).logits
    assert a.shape == b.shape and torch.allclose(a, b, atol=1e-5)
    with pytest.raises(Exception, match="no config.json"):
        convert_llava(tmp_path / "nothing", clip_dir, tmp_path / "x")


def test_llava_predict_end_to_end(tiny_hf: Path, eval_store) -> None:
    from evaluation.items import SplitPart, load_items
    from evaluation.pipeline import evaluate_run, predict_run

    items = load_items(eval_store, SplitPart("ev", "test"))[:5]
    result = predict_run(eval_store, predictor=f"llava:{tiny_hf}", split=SplitPart("ev", "test"), name="tiny-llava",
                         options={"batch_size": 2, "max_new_tokens": 4, "device": "cpu"}, items=items)
    assert result.stored == 5 and not result.problems
    run = eval_store.prediction_run("tiny-llava")
    assert run.settings["num_additional_image_tokens"] == 1 and run.settings["dtype"] == "float32"
    frame = eval_store.prediction_frame(run.run_id)
    assert len(frame) == 5 and frame.text.map(lambda t: isinstance(t, str)).all()
    ev = evaluate_run(eval_store, "tiny-llava", cosine=False)
    assert ev.n == len(load_items(eval_store, SplitPart("ev", "test")))
