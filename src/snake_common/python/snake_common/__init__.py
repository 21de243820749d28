"""Python side of snake_common: helpers shared by the workspace's rostests, benches and scripts."""
