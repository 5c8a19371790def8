//! Writing frames to PNG, EXR and NPY files.
