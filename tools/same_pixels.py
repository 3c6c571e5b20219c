#!/usr/bin/env python3
"""Compares the pixels of EXR images, ignoring their headers (which carry a provenance
digest of the input and settings, so two renders of one scene under different options
differ there even when every pixel is the same).

    tools/same_pixels.py REFERENCE.exr OTHER.exr [OTHER.exr ...]

Prints one line per other image: "identical", or the channels that differ, how many
pixels, and the largest difference. Exits 1 if any differs. Needs the OpenEXR and numpy
Python packages.
"""
import sys

import numpy as np
import OpenEXR


def bits(x):
    """The raw bits of a float array, so that NaNs and signed zeros compare too."""
    return x.view(np.dtype(f"u{x.dtype.itemsize}"))


def channels(path):
    with OpenEXR.File(path) as f:
        return {name: np.array(c.pixels) for name, c in f.channels().items()}


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ref = channels(sys.argv[1])
    status = 0
    for other in sys.argv[2:]:
        img = channels(other)
        if sorted(img) != sorted(ref):
            print(f"{other}: channels {sorted(img)} against {sorted(ref)}")
            status = 1
            continue
        diffs = []
        for name, a in ref.items():
            b = img[name]
            if a.shape != b.shape:
                diffs.append(f"{name}: shape {b.shape} against {a.shape}")
            else:
                ne = bits(a) != bits(b)
                if ne.any():
                    n = np.count_nonzero(ne.any(axis=-1) if ne.ndim == 3 else ne)
                    d = np.abs(a.astype(np.float64) - b.astype(np.float64))
                    diffs.append(f"{name}: {n} pixels, largest {np.nanmax(d):.3g}")
        if diffs:
            print(f"{other}: DIFFERENT ({'; '.join(diffs)})")
            status = 1
        else:
            print(f"{other}: identical")
    sys.exit(status)


if __name__ == "__main__":
    main()
