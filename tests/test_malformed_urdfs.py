"""Malformed and hostile URDFs: the corpus in tests/data/malformed/ and a mutation fuzzer over the bundled robots.

Every file loads (with finite dynamics) or raises an mm-dyn error naming the element at fault,
quickly: none hangs, none exhausts memory, none expands an entity or reads a local file.
"""

from __future__ import annotations

import json
import time
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mm_dyn
from mm_dyn.bundled import BUNDLED
from mm_dyn.urdf_validation import MAX_LINKS, URDFWarning, validate_urdf_xml

from .conftest import hypothesis_examples

CORPUS = Path(__file__).parent / "data" / "malformed"
EXPECTED: dict[str, str | None] = json.loads((CORPUS / "EXPECTED.json").read_text())
PLATFORM = mm_dyn.DifferentialDrive("wheel_left", "wheel_right")


@pytest.fixture(scope="module", autouse=True)
def _warm():
    """Load once first, so that the time limits below measure the checks, not the first imports."""
    mm_dyn.load(CORPUS / "valid.urdf", platform=PLATFORM, end_effector="tool")


def _finite_dynamics_or_named_error(robot, seed: int = 0) -> None:
    """v' at the neutral and at a random state is finite, or the dynamics raise an mm-dyn error."""
    rng = np.random.default_rng(seed)
    for q in (robot.neutral(), robot.random_configuration(rng)):
        try:
            vdot = robot.forward_dynamics(q, rng.normal(size=robot.nv), rng.normal(size=robot.nu))
        except mm_dyn.MmDynError:
            continue
        assert np.isfinite(vdot).all()


def test_every_corpus_file_has_its_expectation():
    files = {p.name for p in CORPUS.glob("*.urdf")}
    assert files == set(EXPECTED)
    assert len(files) >= 60


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_file_loads_or_names_the_element_at_fault(name):
    expected = EXPECTED[name]
    start = time.perf_counter()
    if expected is None or expected.startswith("warns: "):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            robot = mm_dyn.load(CORPUS / name, platform=PLATFORM, end_effector="tool")
        messages = [str(w.message) for w in caught if issubclass(w.category, URDFWarning)]
        if expected is None:
            assert messages == []
        else:
            assert any(expected[len("warns: ") :] in m for m in messages), messages
        _finite_dynamics_or_named_error(robot)
    else:
        with pytest.raises(mm_dyn.URDFError) as info:
            mm_dyn.load(CORPUS / name, platform=PLATFORM, end_effector="tool")
        assert expected in str(info.value)
        assert name in str(info.value)  # the file is named too
    assert time.perf_counter() - start < 5.0  # none hangs (each takes milliseconds; a loaded CI machine more)


def test_a_moving_joint_without_mass_raises_a_named_error_in_the_dynamics_not_nan():
    with pytest.warns(URDFWarning, match="joint2"):
        robot = mm_dyn.load(CORPUS / "missing_inertial_on_a_moving_leaf.urdf", platform=PLATFORM, end_effector="tool")
    with pytest.raises(mm_dyn.SingularConfigurationError, match="K = Fᵀ M F"):
        robot.forward_dynamics(robot.neutral(), np.zeros(robot.nv), np.zeros(robot.nu))
    # locking it is the remedy the warning names: then the robot has its dynamics
    with pytest.warns(URDFWarning, match="locked_joints"):  # the file is checked before the joint is locked
        locked = mm_dyn.load(
            CORPUS / "missing_inertial_on_a_moving_leaf.urdf",
            platform=PLATFORM,
            end_effector="tool",
            locked_joints=["joint2"],
        )
    assert np.isfinite(locked.forward_dynamics(locked.neutral(), np.zeros(locked.nv), np.zeros(locked.nu))).all()


def test_a_non_unit_axis_is_normalised_to_the_same_model():
    unit = mm_dyn.load(CORPUS / "valid.urdf", platform=PLATFORM, end_effector="tool")
    scaled = mm_dyn.load(CORPUS / "non_unit_axis.urdf", platform=PLATFORM, end_effector="tool")
    q = unit.random_configuration(np.random.default_rng(1))
    np.testing.assert_allclose(scaled.mass_matrix(q), unit.mass_matrix(q), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(scaled.end_effector_position(q), unit.end_effector_position(q), rtol=0, atol=1e-12)


def test_billion_laughs_is_refused_in_well_under_a_second_without_expanding():
    text = (CORPUS / "billion_laughs.urdf").read_text()
    assert text.count("<!ENTITY") == 10 and "&lol9;" in text  # 10^9 "lol" when expanded (~3 GB)
    # the construction is real: three levels of it expand 1000-fold under a default expat parser
    small = '<!DOCTYPE r [<!ENTITY lol0 "lol">' + "".join(
        f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 4)
    )
    root = ET.fromstring(small + ']><r a="&lol3;"/>')
    assert root.get("a") == "lol" * 1000
    start = time.perf_counter()
    with pytest.raises(mm_dyn.URDFError, match="declares an XML entity"):
        validate_urdf_xml(text, "billion_laughs")
    with pytest.raises(mm_dyn.URDFError, match="declares an XML entity"):
        mm_dyn.load(CORPUS / "billion_laughs.urdf", platform=PLATFORM, end_effector="tool")
    assert time.perf_counter() - start < 0.5  # both together take well under a millisecond


def test_an_external_entity_reads_no_local_file(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-CONTENT")
    valid = (CORPUS / "valid.urdf").read_text()
    for doctype in (
        f'<!DOCTYPE robot [<!ENTITY s SYSTEM "{secret.as_uri()}">]>',
        f'<!DOCTYPE robot [<!ENTITY % p SYSTEM "{secret.as_uri()}"> %p;]>',
    ):
        path = tmp_path / "hostile.urdf"
        path.write_text(doctype + "\n" + valid.replace('name="corpus"', 'name="&s;"'))
        with pytest.raises(mm_dyn.URDFError) as info:
            mm_dyn.load(path, platform=PLATFORM, end_effector="tool")
        assert "TOP-SECRET" not in str(info.value)
    # an external DTD is refused before it could be fetched
    path.write_text(f'<!DOCTYPE robot SYSTEM "{secret.as_uri()}">\n' + valid.replace('name="corpus"', 'name="&s;"'))
    with pytest.raises(mm_dyn.URDFError, match="names an external DTD") as info:
        mm_dyn.load(path, platform=PLATFORM, end_effector="tool")
    assert "TOP-SECRET" not in str(info.value)
    # an entity that is not declared is an error, not an empty string
    path.write_text(valid.replace('name="corpus"', 'name="&s;"'))
    with pytest.raises(mm_dyn.URDFError, match="undefined entity"):
        mm_dyn.load(path, platform=PLATFORM, end_effector="tool")


def test_ten_thousand_links_are_refused_quickly_and_a_long_chain_loads(tmp_path):
    def chain(n: int) -> str:
        links = "".join(
            f'<link name="l{i}"><inertial><mass value="0.1"/>'
            '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>'
            for i in range(n)
        )
        joints = "".join(
            f'<joint name="j{i}" type="fixed"><parent link="l{i - 1}"/><child link="l{i}"/>'
            '<origin xyz="0 0 0.001"/></joint>'
            for i in range(1, n)
        )
        return f'<robot name="big">{links}{joints}</robot>'

    big = chain(10_000)
    start = time.perf_counter()
    with pytest.raises(mm_dyn.URDFError, match=f"10000 links; mm-dyn loads at most {MAX_LINKS}"):
        validate_urdf_xml(big, "big")
    assert time.perf_counter() - start < 2.0  # 0.2 s on one core
    validate_urdf_xml(chain(MAX_LINKS), "long")  # iterative checks: no recursion limit on a deep tree
    deep = "<robot name='d'><link name='a'/>" + "<x>" * 100_000 + "</x>" * 100_000 + "</robot>"
    validate_urdf_xml(deep, "deep")  # unknown nested tags: no recursion either


def test_validation_of_a_non_text_description_is_a_urdf_error():
    with pytest.raises(mm_dyn.URDFError, match="must be text"):
        validate_urdf_xml(b"<robot/>", "bytes")  # type: ignore[arg-type]


def test_published_urdfs_load_or_name_their_fault():
    """example-robot-data's 77 files: each passes or gets a URDFError naming an element (checks only, no load)."""
    path, _ = mm_dyn.example_robot_data_urdf("ur5")
    root = Path(path).parents[2]
    files = sorted(root.rglob("*.urdf"))
    assert len(files) > 30
    refused = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", URDFWarning)
        for f in files:
            try:
                validate_urdf_xml(f.read_text(errors="replace"), f.name)
            except mm_dyn.URDFError as exc:
                refused[f.name] = exc.reason
    assert all("<" in reason for reason in refused.values()), refused  # an element or a tag is named
    # the ones that are broken: a child link that does not exist, an inertia that is not positive, an empty robot
    assert "names the child link 'Z_propeller'" in refused["falcon.urdf"]
    assert "<link name='body'> <inertia> is not positive semi-definite" in refused["romeo_laas_small.urdf"]
    assert refused["ur3.urdf"] == "<robot> has no <link>"
    for good in ("ur5_robot.urdf", "tiago.urdf", "panda.urdf", "pr2.urdf"):
        assert good not in refused


# -- the mutation fuzzer ---------------------------------------------------------------------------
NUMBERS = ("nan", "inf", "-inf", "-1", "0", "1e308", "-1e308", "1e-300", "abc", "", "1 2", "0x10")
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar", "ball", "")
MUTATIONS = ("number", "delete", "duplicate", "joint_type", "relink", "mimic", "truncate", "junk", "rename")


def _mutate(text: str, rng: np.random.Generator, mutation: str) -> str:
    if mutation == "truncate":
        return text[: int(rng.integers(0, len(text)))]
    if mutation == "junk":
        k = int(rng.integers(0, len(text)))
        return text[:k] + str(rng.choice(["<", ">", "&", '"', "<!--", "]]>", "\x00", "&amp;", "<x>"])) + text[k:]
    root = ET.fromstring(text)
    elems = list(root.iter())
    parents = {c: p for p in elems for c in p}
    links = [e.get("name") for e in root.findall("link")]
    joints = root.findall("joint")
    if mutation == "number":
        numeric = [(e, a) for e in elems for a, v in e.attrib.items() if a not in ("name", "link", "joint", "type")]
        e, a = numeric[int(rng.integers(len(numeric)))]
        parts = e.get(a).split()
        parts[int(rng.integers(len(parts)))] = str(rng.choice(NUMBERS)) if parts else "nan"
        e.set(a, " ".join(parts))
    elif mutation == "delete":
        e = elems[int(rng.integers(1, len(elems)))]
        parents[e].remove(e)
    elif mutation == "duplicate":
        e = elems[int(rng.integers(1, len(elems)))]
        parents[e].append(e)
    elif mutation == "joint_type":
        joints[int(rng.integers(len(joints)))].set("type", str(rng.choice(JOINT_TYPES)))
    elif mutation == "relink":
        j = joints[int(rng.integers(len(joints)))]
        end = j.find(str(rng.choice(["parent", "child"])))
        if end is not None:
            end.set("link", str(rng.choice([*links, "ghost"])))
    elif mutation == "mimic":
        j = joints[int(rng.integers(len(joints)))]
        other = joints[int(rng.integers(len(joints)))].get("name")
        ET.SubElement(j, "mimic", joint=other, multiplier=str(rng.choice(["1", "-2", "nan", "0"])))
    elif mutation == "rename":
        e = [x for x in elems if x.get("name")][int(rng.integers(len([x for x in elems if x.get("name")])))]
        e.set("name", str(rng.choice([*links, "", "x"])))
    return ET.tostring(root, encoding="unicode")


def _load_mutant(tmp_path: Path, name: str, seed: int, mutation: str) -> None:
    bundled = BUNDLED[name]
    text = (mm_dyn.urdf_directory() / bundled.file).read_text()
    mutant = _mutate(text, np.random.default_rng(seed), mutation)
    path = tmp_path / f"{name}_{mutation}_{seed}.urdf"
    path.write_text(mutant)
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", URDFWarning)
            robot = mm_dyn.load(path, platform=bundled.platform, end_effector=bundled.end_effector)
    except mm_dyn.MmDynError as exc:
        assert str(exc)
    else:
        _finite_dynamics_or_named_error(robot, seed)
    assert time.perf_counter() - start < 5.0


@given(
    name=st.sampled_from(sorted(BUNDLED)),
    seed=st.integers(0, 2**31 - 1),
    mutation=st.sampled_from(MUTATIONS),
)
@settings(max_examples=hypothesis_examples(60))
def test_mutated_bundled_urdfs_load_or_raise_an_mm_dyn_error(tmp_path_factory, name, seed, mutation):
    _load_mutant(tmp_path_factory.mktemp("mutants"), name, seed, mutation)


@pytest.mark.slow
def test_mutation_sweep_of_three_thousand_files(tmp_path):
    for i in range(3000):
        name = sorted(BUNDLED)[i % len(BUNDLED)]
        mutation = MUTATIONS[(i // len(BUNDLED)) % len(MUTATIONS)]
        try:
            _load_mutant(tmp_path, name, i, mutation)
        except AssertionError as exc:
            raise AssertionError(f"mutant {name}/{mutation}/seed {i}: {exc}") from exc
