"""nudge as tools for language-model agents: a Model Context Protocol server over the typed client.

    python -m clients.mcp --target 127.0.0.1:50051            # stdio (what MCP clients spawn)
    python -m clients.mcp --target 127.0.0.1:50051 --http 8765 # streamable HTTP on 127.0.0.1:8765/mcp

It is a client of the gRPC service like ``clients/cli.py`` (it never imports ``service/``): every tool call
is one :class:`~clients.client.NudgeClient` call, its answer turned into a typed JSON object in the
domain's display unit (reacher cm, nav2d cells).

- :mod:`~clients.mcp.config`: the server's options (flags or ``NUDGE_*`` variables) and the client they open
- :mod:`~clients.mcp.inputs`: what a tool takes (trajectories by value or by example name, asks)
- :mod:`~clients.mcp.outputs`: what a tool returns (the output schemas)
- :mod:`~clients.mcp.convert`: client results -> outputs, in display units, with notes on what to do next
- :mod:`~clients.mcp.arrays`: arrays inline, or as ``nudge://arrays/ID`` resources when large
- :mod:`~clients.mcp.errors`: a refused call -> an ``isError`` tool result with the service's message
- :mod:`~clients.mcp.descriptions`: the words an agent reads about each tool
- :mod:`~clients.mcp.tools`: the tools themselves
- :mod:`~clients.mcp.resources`: recordings (``nudge://recordings/NAME``) and stored arrays
- :mod:`~clients.mcp.server`: the MCP server that holds them, on stdio or streamable HTTP
"""
