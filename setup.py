"""Package layout that pyproject.toml cannot express: the example vehicles as package data.

Everything else (metadata, dependencies, entry point) is in pyproject.toml.
"""

from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["rocketlin", "rocketlin.*"]) + ["rocketlin._vehicles"],
    package_dir={"rocketlin._vehicles": "vehicles"},
    # package data (the vehicle files, the margins.json schema): [tool.setuptools.package-data]
)
