"""The compiled module's submodules re-exported as the package's modules (hudor.reward, ...)."""


def reexport(namespace, native):
    """Copies native's public names into namespace (a module's globals()); returns their list."""
    names = [n for n in dir(native) if not n.startswith("_")]
    for n in names:
        namespace[n] = getattr(native, n)
    return names
