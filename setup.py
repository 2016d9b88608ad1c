"""Maps the top-level ``services/`` folder into the package as ``ait.services``.

Kept beside pyproject.toml only because a mapped folder's sub-packages must be listed, and listing
them by hand would let a new service silently go missing from an install.
"""

from setuptools import find_packages, setup

setup(
    packages=[
        "ait",
        *(f"ait.{name}" for name in find_packages("ait")),
        "ait.services",
        *(f"ait.services.{name}" for name in find_packages("services")),
    ],
    package_dir={"ait": "ait", "ait.services": "services"},
)
