"""Robot descriptions as ROS ships them, read without ROS.

- :mod:`~mm_dyn.description.packages`: ROS packages in ``package_dirs``,
  ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH`` (``$(find pkg)``, ``package://``);
- :mod:`~mm_dyn.description.xacro`: ``.urdf.xacro`` expanded with the PyPI ``xacro``
  (a ``$(find pkg)`` of a package not found is an error only where the model needs it:
  see :mod:`~mm_dyn.description._unresolved`);
- :mod:`~mm_dyn.description.meshes`: a wheel's radius from its mesh;
- :mod:`~mm_dyn.description.reading`: one reading of a description for every consumer.

Example::

    desc = mm_dyn.read_description("my_robot_description/urdf/robot.urdf.xacro",
                                   package_dirs=["~/ws/src"], xacro_args={"prefix": ""})
    robot = mm_dyn.load(desc, mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"), "tool0")
    for r in desc.wheel_radii(robot.platform):
        print(r.describe())
"""

from .meshes import MeshRadius, mesh_vertices, mesh_wheel_radius
from .packages import PackageIndex, enclosing_package, package_name
from .reading import Description, WheelRadius, read_description, robot_name
from .xacro import UnresolvedPackageWarning, XacroResult, expand_xacro

__all__ = [
    "Description",
    "MeshRadius",
    "PackageIndex",
    "UnresolvedPackageWarning",
    "WheelRadius",
    "XacroResult",
    "enclosing_package",
    "expand_xacro",
    "mesh_vertices",
    "mesh_wheel_radius",
    "package_name",
    "read_description",
    "robot_name",
]
