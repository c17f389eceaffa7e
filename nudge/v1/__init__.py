"""Generated wire types of the nudge.v1 API (from proto/nudge/v1). Regenerate with ``bash proto/generate.sh``."""
