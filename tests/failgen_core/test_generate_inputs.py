"""generate with bad inputs: one line naming the input, nothing written (issue 8). No simulation runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from explorer.cli import main
from failgen_core.errors import FailAtlasError, GenerationError, InputFileError
from failgen_core.generation import GenerationOptions, check_options, run_generation, select
from failgen_core.sim.camera import MAX_IMAGE_SIZE, Renderer
from failgen_core.tasks.library import get_task
from failgen_core.tasks.schema import TaskFileError


def _error_lines(capsys: pytest.CaptureFixture[str]) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


def test_missing_task_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nope.yaml"
    with pytest.raises(TaskFileError, match="no such task file"):
        get_task(str(missing))
    out = tmp_path / "out"
    assert main(["generate", "--out", str(out), "--tasks", str(missing), "--seeds", "1"]) == 2
    assert _error_lines(capsys) == [f"failatlas: error: {missing}: no such task file"]
    assert not out.exists()
    (tmp_path / "folder.yaml").mkdir()
    assert main(["generate", "--out", str(out), "--tasks", str(tmp_path / "folder.yaml")]) == 2
    assert len(_error_lines(capsys)) == 1 and not out.exists()


def test_unreadable_template_file_leaves_no_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: b: c\n")
    for templates in (bad, tmp_path / "missing.yaml"):
        out = tmp_path / "out"
        assert main(["generate", "--out", str(out), "--tasks", "pick_and_lift", "--seeds", "1",
                     "--templates", str(templates)]) == 2
        err = _error_lines(capsys)
        assert len(err) == 1 and str(templates) in err[0]
        assert not out.exists(), "a refused generate must leave no --out folder behind"


def test_missing_failures_folder_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    typo = tmp_path / "failurs"
    assert main(["generate", "--out", str(out), "--tasks", "pick_and_lift", "--failures", str(typo)]) == 2
    err = _error_lines(capsys)
    assert len(err) == 1 and str(typo) in err[0] and "does not exist" in err[0]
    assert not out.exists()
    options = GenerationOptions(root=out, tasks=("pick_and_lift",), failures_dir=str(typo))
    with pytest.raises(InputFileError, match="failure config folder .* does not exist"):
        run_generation(options)
    assert not out.exists()


def test_tasks_without_a_config_are_named(tmp_path: Path) -> None:
    configs = tmp_path / "configs"
    configs.mkdir()
    options = GenerationOptions(root=tmp_path / "out", tasks=("pick_and_lift",), failures_dir=str(configs))
    notes = check_options(options)
    assert len(notes) == 1
    assert "pick_and_lift" in notes[0] and str(configs) in notes[0] and "default" in notes[0]
    assert "packaged" in notes[0]
    assert check_options(GenerationOptions(root=tmp_path / "out", tasks=("pick_and_lift",))) == []
    assert not (tmp_path / "out").exists()


def test_library_messages_name_parameters_not_flags(tmp_path: Path) -> None:
    root = tmp_path / "out"
    cases = [
        {"seeds": 0}, {"workers": 0}, {"image_size": MAX_IMAGE_SIZE + 1}, {"image_size": 8},
        {"shard_index": 2, "num_shards": 2}, {"cameras": ("front", "front")}, {"types": ("bogus",)},
    ]
    for change in cases:
        options = GenerationOptions(root=root, tasks=("pick_and_lift",), **change)  # type: ignore[arg-type]
        with pytest.raises(GenerationError) as info:
            run_generation(options)
        assert "--" not in str(info.value), str(info.value)
        assert isinstance(info.value, FailAtlasError)
    with pytest.raises(GenerationError, match="shard_index") as info:
        select([], 3, 2)
    assert "--" not in str(info.value)
    assert not root.exists()


def test_image_size_limits_agree(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The CLI, the generation options and the renderer accept exactly the same sizes."""
    with pytest.raises(ValueError, match=f"16..{MAX_IMAGE_SIZE}"):
        Renderer(size=MAX_IMAGE_SIZE + 1)
    assert main(["generate", "--out", str(tmp_path / "o"), "--tasks", "pick_and_lift",
                 "--image-size", str(MAX_IMAGE_SIZE + 1)]) == 2
    assert f"16..{MAX_IMAGE_SIZE}" in capsys.readouterr().err
    check_options(GenerationOptions(root=tmp_path / "o", tasks=("pick_and_lift",), image_size=MAX_IMAGE_SIZE))


def test_broken_yaml_task_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nkeyframes: [a\n  b: c\n")
    out = tmp_path / "out"
    assert main(["generate", "--out", str(out), "--tasks", str(bad)]) == 2
    err = _error_lines(capsys)
    assert len(err) == 1 and err[0].startswith(f"failatlas: error: {bad}: invalid YAML at line 3, column")
    assert not out.exists()
