"""The checkout's studies/ folder, shipped inside the package as ``exleaf.studies`` (see ``exleaf.paths``)."""
