# Installs the snake_common Python module (rostest and script helpers) through catkin_python_setup().
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["snake_common"], package_dir={"": "python"}))
