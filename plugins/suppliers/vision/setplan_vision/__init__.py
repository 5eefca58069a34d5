"""Component supplier plugin: cameras and localization (open3d point clouds, pycolmap poses)."""
