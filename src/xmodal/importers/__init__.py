"""Importers that turn real robot logs (ROS 1/ROS 2 bags, CSV files) into the raw-recording format
(docs/raw-format.md), so that a lab's recordings run through the same DAG as the twin's."""

from xmodal.importers.csv import import_csv
from xmodal.importers.rosbag import import_rosbag

__all__ = ["import_csv", "import_rosbag"]
