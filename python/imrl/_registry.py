"""The package's one plugin registry: the built-in plugins, then the folders of IMRL_PLUGIN_PATH."""

from . import _imrl, _locations

_registry = None


def get():
    global _registry
    if _registry is None:
        _registry = _imrl.Registry(_locations.PLUGIN_DIR)
    return _registry


def plugins():
    """Every plugin library on the search path, as `imrl plugins --json` lists them: a list of dicts
    with id, kind, version, summary, path, status, provides and needs, or, for a broken file, id
    (None when unknown), path, status "broken" and error."""
    return get().plugins()


def describe(id):
    """What `imrl describe ID` shows, as a dict: id, kind, version, summary, path, provides, needs,
    params (a list of dicts: name, type, default, min, max, choices, unit, description) and text,
    the table the command prints."""
    return get().describe(id)
