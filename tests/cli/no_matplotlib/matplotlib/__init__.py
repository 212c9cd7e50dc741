# Stand-in that makes `import matplotlib` fail, to test the report on a machine without it.
raise ImportError("matplotlib is hidden by tests/cli/no_matplotlib")
