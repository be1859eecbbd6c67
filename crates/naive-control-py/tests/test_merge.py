"""`merge` from Python: the parts of a sharded run, made by the command line, put back
together byte for byte, and a part that does not fit refused by name."""

import pytest

import naive_control as nc
from conftest import REPOSITORY

STUDY = str(REPOSITORY / "studies" / "mass-delay.toml")
MONTECARLO = ["montecarlo", "--uncertain", "mass=uniform:0.5:2", "--controllers", "pd",
              "--samples", "12", "--seed", "4"]


def shards(cli, tmp_path, args, count, suffix):
    """The parts of `args` run as `count` shards, written to files, last shard first."""
    paths = []
    for index in reversed(range(count)):
        code, out, err = cli(*args, "--shard", f"{index}/{count}")
        assert code == 0, err
        path = tmp_path / f"part-{index}{suffix}"
        path.write_text(out)
        paths.append(path)
    return paths


def whole(cli, args):
    code, out, err = cli(*args)
    assert code == 0, err
    return out


def test_study_file_parts_merge_into_the_unsharded_json(cli, tmp_path):
    args = ["run", STUDY, "--format", "json"]
    parts = shards(cli, tmp_path, args, 2, ".json")
    out = tmp_path / "merged.json"
    nc.merge(out, parts)
    assert out.read_text() == whole(cli, args)


def test_montecarlo_parts_merge_into_the_unsharded_lines(cli, tmp_path):
    parts = shards(cli, tmp_path, MONTECARLO, 3, ".jsonl")
    out = tmp_path / "merged.jsonl"
    nc.merge(str(out), [str(p) for p in parts])
    assert out.read_text() == whole(cli, MONTECARLO)


def test_a_part_that_does_not_fit_is_refused_by_name(cli, tmp_path):
    parts = shards(cli, tmp_path, MONTECARLO, 2, ".jsonl")
    (tmp_path / "other").mkdir()
    other = shards(cli, tmp_path / "other", [*MONTECARLO[:-1], "5"], 2, ".other.jsonl")
    out = tmp_path / "merged.jsonl"
    with pytest.raises(ValueError, match=r"part-1\.other\.jsonl.*another run"):
        nc.merge(out, [parts[1], other[0]])
    cut = tmp_path / "cut.jsonl"
    cut.write_text("".join(parts[0].read_text().splitlines(keepends=True)[:-1]))
    with pytest.raises(ValueError, match=r"cut\.jsonl.*a shard cut short"):
        nc.merge(out, [cut, parts[1]])
    with pytest.raises(ValueError, match="1 of the 2 shards is missing"):
        nc.merge(out, [parts[0]])
    with pytest.raises(ValueError, match="no part given"):
        nc.merge(out, [])
    assert not out.exists()
