"""The checkout's data/ folder, shipped inside the package as ``exleaf.data`` (see ``exleaf.paths``)."""
