"""Robot description files shipped with hic (installed as ``hic.robot_files``)."""
