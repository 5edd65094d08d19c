"""The CBL grammar, shipped in the wheel as cbl.grammar."""
