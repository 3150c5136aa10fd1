kind: mcp
variables:
  x: {F: "x - 1"}
