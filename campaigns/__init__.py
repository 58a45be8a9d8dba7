"""The checkout's campaigns/ folder, shipped inside the package as ``exleaf.campaigns`` (see ``exleaf.paths``)."""
