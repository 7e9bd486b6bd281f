"""The cache folder (:mod:`ffstwin.cache`): where it is, and a private temporary folder when
it cannot be written."""

from ffstwin.cache import cache_folder, cache_root
from ffstwin.sim.native.loader import cache_dir


def test_the_root_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("FFSTWIN_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_root() == tmp_path / "xdg" / "ffstwin"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_root() == tmp_path / "home" / ".cache" / "ffstwin"
    monkeypatch.setenv("FFSTWIN_CACHE_DIR", str(tmp_path / "mine"))  # wins over both
    assert cache_root() == tmp_path / "mine"


def test_a_folder_is_created_and_the_native_library_keeps_its_own(monkeypatch, tmp_path):
    monkeypatch.setenv("FFSTWIN_CACHE_DIR", str(tmp_path / "cache"))
    assert cache_folder("flights") == tmp_path / "cache" / "flights"
    assert (tmp_path / "cache" / "flights").is_dir()
    assert list((tmp_path / "cache" / "flights").iterdir()) == []  # the probe is gone
    assert cache_dir() == tmp_path / "cache" / "native"


def test_an_unwritable_cache_is_a_private_temporary_folder(monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")  # a file where the cache root would be: mkdir fails
    monkeypatch.setenv("FFSTWIN_CACHE_DIR", str(blocker))
    folder = cache_folder("flights")
    assert folder.is_dir() and folder.name.startswith("ffstwin-flights-")
    assert not folder.is_relative_to(blocker)
    folder.rmdir()
