"""The numba cache of the kernels is stamped with all of ``vsi.core``'s sources
(``vsi.core._jit``): a kernel compiles in the functions it calls from other files, so a change
to any of them must recompile it, where numba alone would compare its own file only."""

from pathlib import Path

from numba.core import caching

from vsi.core import _jit, train_integrator, train_step
from vsi.core._jit import CORE, _CoreInTree, _digest, sources_stamp


def test_the_kernels_of_vsi_core_are_stamped_with_the_whole_folder():
    kernel = train_integrator.integrate_train
    locator = kernel._cache._impl._locator
    assert isinstance(locator, _jit._CoreSources)
    stamp = locator.get_source_stamp()
    assert stamp == sources_stamp()
    # numba's own stamp would be the hash of train_integrator.py alone
    own = caching.InTreeCacheLocator.from_function(kernel.py_func, train_integrator.__file__)
    assert own.get_source_stamp() != stamp
    # and train_newton, which integrate_train compiles in, has the same one
    assert train_step.train_newton._cache._impl._locator.get_source_stamp() == stamp


def test_the_stamp_follows_every_file_of_the_folder(tmp_path):
    files = []
    for name in ("a.py", "b.py"):
        f = tmp_path / name
        f.write_text(f"# {name}\nX = 1\n")
        files.append(f)

    def stamp():
        return _digest(tuple((str(f), f.stat().st_mtime_ns, f.stat().st_size) for f in files))

    before = stamp()
    files[1].write_text("# b.py\nX = 2\n")  # a callee's file changes, not the caller's
    after = stamp()
    assert after != before
    files[1].write_text("# b.py\nX = 1\n")
    assert stamp() == before  # contents, not times: a copy of the sources shares the kernels


def test_other_files_keep_numbas_own_locators(tmp_path):
    f = tmp_path / "elsewhere.py"
    f.write_text("def g():\n    return 1\n")
    namespace = {}
    exec(compile(f.read_text(), str(f), "exec"), namespace)
    assert _CoreInTree.from_function(namespace["g"], str(f)) is None
    assert Path(train_step.__file__).resolve().parent == CORE
    # before numba's own, in numba's order: a user's cache folder, the sources' own, the
    # user-wide one of a folder that cannot be written
    assert caching.CacheImpl._locator_classes[:3] == [
        _jit._CoreUserProvided, _jit._CoreInTree, _jit._CoreUserWide]
