from ait.model_library import library_folder, load_object, object_types
from ait.model_library.files import REPO_LIBRARY
from tests.fixtures.model_library import assert_refused


def test_the_library_is_the_argument_else_the_environment_else_the_repos(library, monkeypatch, tmp_path):
    assert library_folder() == library.folder.resolve()
    assert library_folder(tmp_path / "other") == (tmp_path / "other").resolve()
    monkeypatch.delenv("AIT_MODEL_LIBRARY")
    assert library_folder() == REPO_LIBRARY


def test_shared_parts_are_not_object_types():
    assert "cube_50mm" in object_types() and not any(name.startswith("_") for name in object_types())


def test_a_file_that_is_not_yaml_is_refused(library):
    path = library.write("objects", "table", "description: [unclosed\n")
    assert_refused(lambda: load_object("table"), path, "", r"not valid YAML: line 2: expected ',' or ']'")


def test_a_key_given_twice_is_refused_rather_than_the_last_one_kept(library):
    path = library.path("objects", "table")
    path.write_text(path.read_text() + "mass_kg: 20.0\n")
    refusal = r"not valid YAML: line \d+: duplicate key 'mass_kg'"
    assert_refused(lambda: load_object("table"), path, "", refusal)


def test_a_file_must_be_a_mapping(library):
    path = library.write("objects", "table", "- mass_kg: 1.0\n")
    assert_refused(lambda: load_object("table"), path, "", "must be a mapping")


def test_extends_must_name_a_file_beside_it(library):
    path = library.edit("objects", "cube_50mm", lambda d: d.update(extends="_sphere"))
    assert_refused(lambda: load_object("cube_50mm"), path, "extends", "no file '_sphere'")


def test_extends_must_not_go_round_in_a_circle(library):
    library.edit("objects", "_cube", lambda d: d.update(extends="cube_75mm"))
    assert_refused(lambda: load_object("cube_50mm"), library.path("objects", "cube_75mm"), "extends",
                   "circular: cube_50mm -> _cube -> cube_75mm -> _cube")


def test_a_derived_file_overrides_single_fields_of_its_base(library):
    library.write("objects", "cube_50mm_slippery", """\
        extends: cube_50mm
        description: a waxed 5 cm cube
        friction: {lateral: 0.1}
        grasps:
          - {name: top, squeeze: 0.9}
        """)
    cube, waxed = load_object("cube_50mm"), load_object("cube_50mm_slippery")
    assert (waxed.friction.lateral, waxed.friction.rolling) == (0.1, cube.friction.rolling)
    assert waxed.grasp("top_90").squeeze == 0.9 and waxed.grasp("top_0").preshape == cube.grasp("top_0").preshape
