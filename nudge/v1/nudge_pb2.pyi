from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class DType(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    DTYPE_UNSPECIFIED: _ClassVar[DType]
    DTYPE_FLOAT32: _ClassVar[DType]

class ReadingPath(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    READING_PATH_UNSPECIFIED: _ClassVar[ReadingPath]
    READING_PATH_GRAMMAR: _ClassVar[ReadingPath]
    READING_PATH_RULES: _ClassVar[ReadingPath]
    READING_PATH_ENCODER: _ClassVar[ReadingPath]
    READING_PATH_ASK: _ClassVar[ReadingPath]
    READING_PATH_CONVERSATION: _ClassVar[ReadingPath]

class Decoding(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    DECODING_UNSPECIFIED: _ClassVar[Decoding]
    DECODING_ANCHORED: _ClassVar[Decoding]
    DECODING_PLAIN: _ClassVar[Decoding]

class Executor(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    EXECUTOR_UNSPECIFIED: _ClassVar[Executor]
    EXECUTOR_MUJOCO: _ClassVar[Executor]
    EXECUTOR_IDENTIFIED_DYNAMICS: _ClassVar[Executor]
    EXECUTOR_GRID_WALK: _ClassVar[Executor]

class TurnKind(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    TURN_KIND_UNSPECIFIED: _ClassVar[TurnKind]
    TURN_KIND_NEW: _ClassVar[TurnKind]
    TURN_KIND_MORE: _ClassVar[TurnKind]
    TURN_KIND_LESS: _ClassVar[TurnKind]
    TURN_KIND_UNDO: _ClassVar[TurnKind]
    TURN_KIND_RESTART: _ClassVar[TurnKind]
    TURN_KIND_REPLACE: _ClassVar[TurnKind]
DTYPE_UNSPECIFIED: DType
DTYPE_FLOAT32: DType
READING_PATH_UNSPECIFIED: ReadingPath
READING_PATH_GRAMMAR: ReadingPath
READING_PATH_RULES: ReadingPath
READING_PATH_ENCODER: ReadingPath
READING_PATH_ASK: ReadingPath
READING_PATH_CONVERSATION: ReadingPath
DECODING_UNSPECIFIED: Decoding
DECODING_ANCHORED: Decoding
DECODING_PLAIN: Decoding
EXECUTOR_UNSPECIFIED: Executor
EXECUTOR_MUJOCO: Executor
EXECUTOR_IDENTIFIED_DYNAMICS: Executor
EXECUTOR_GRID_WALK: Executor
TURN_KIND_UNSPECIFIED: TurnKind
TURN_KIND_NEW: TurnKind
TURN_KIND_MORE: TurnKind
TURN_KIND_LESS: TurnKind
TURN_KIND_UNDO: TurnKind
TURN_KIND_RESTART: TurnKind
TURN_KIND_REPLACE: TurnKind

class Tensor(_message.Message):
    __slots__ = ("shape", "dtype", "data", "values")
    SHAPE_FIELD_NUMBER: _ClassVar[int]
    DTYPE_FIELD_NUMBER: _ClassVar[int]
    DATA_FIELD_NUMBER: _ClassVar[int]
    VALUES_FIELD_NUMBER: _ClassVar[int]
    shape: _containers.RepeatedScalarFieldContainer[int]
    dtype: DType
    data: bytes
    values: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, shape: _Optional[_Iterable[int]] = ..., dtype: _Optional[_Union[DType, str]] = ..., data: _Optional[bytes] = ..., values: _Optional[_Iterable[float]] = ...) -> None: ...

class Point2(_message.Message):
    __slots__ = ("x", "y")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ...) -> None: ...

class InfoRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class StateField(_message.Message):
    __slots__ = ("name", "unit", "description", "low", "high", "rate_of", "period", "wrap_limit", "input_units")
    NAME_FIELD_NUMBER: _ClassVar[int]
    UNIT_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    LOW_FIELD_NUMBER: _ClassVar[int]
    HIGH_FIELD_NUMBER: _ClassVar[int]
    RATE_OF_FIELD_NUMBER: _ClassVar[int]
    PERIOD_FIELD_NUMBER: _ClassVar[int]
    WRAP_LIMIT_FIELD_NUMBER: _ClassVar[int]
    INPUT_UNITS_FIELD_NUMBER: _ClassVar[int]
    name: str
    unit: str
    description: str
    low: float
    high: float
    rate_of: str
    period: float
    wrap_limit: float
    input_units: _containers.RepeatedCompositeFieldContainer[InputUnit]
    def __init__(self, name: _Optional[str] = ..., unit: _Optional[str] = ..., description: _Optional[str] = ..., low: _Optional[float] = ..., high: _Optional[float] = ..., rate_of: _Optional[str] = ..., period: _Optional[float] = ..., wrap_limit: _Optional[float] = ..., input_units: _Optional[_Iterable[_Union[InputUnit, _Mapping]]] = ...) -> None: ...

class InputUnit(_message.Message):
    __slots__ = ("name", "per_field_unit")
    NAME_FIELD_NUMBER: _ClassVar[int]
    PER_FIELD_UNIT_FIELD_NUMBER: _ClassVar[int]
    name: str
    per_field_unit: float
    def __init__(self, name: _Optional[str] = ..., per_field_unit: _Optional[float] = ...) -> None: ...

class InputLayout(_message.Message):
    __slots__ = ("dt", "unit")
    DT_FIELD_NUMBER: _ClassVar[int]
    UNIT_FIELD_NUMBER: _ClassVar[int]
    dt: float
    unit: str
    def __init__(self, dt: _Optional[float] = ..., unit: _Optional[str] = ...) -> None: ...

class InputReport(_message.Message):
    __slots__ = ("note", "states", "dt", "unit", "model_states", "model_dt")
    NOTE_FIELD_NUMBER: _ClassVar[int]
    STATES_FIELD_NUMBER: _ClassVar[int]
    DT_FIELD_NUMBER: _ClassVar[int]
    UNIT_FIELD_NUMBER: _ClassVar[int]
    MODEL_STATES_FIELD_NUMBER: _ClassVar[int]
    MODEL_DT_FIELD_NUMBER: _ClassVar[int]
    note: str
    states: int
    dt: float
    unit: str
    model_states: int
    model_dt: float
    def __init__(self, note: _Optional[str] = ..., states: _Optional[int] = ..., dt: _Optional[float] = ..., unit: _Optional[str] = ..., model_states: _Optional[int] = ..., model_dt: _Optional[float] = ...) -> None: ...

class InputRules(_message.Message):
    __slots__ = ("continuous", "max_dt", "rest")
    CONTINUOUS_FIELD_NUMBER: _ClassVar[int]
    MAX_DT_FIELD_NUMBER: _ClassVar[int]
    REST_FIELD_NUMBER: _ClassVar[int]
    continuous: bool
    max_dt: float
    rest: float
    def __init__(self, continuous: _Optional[bool] = ..., max_dt: _Optional[float] = ..., rest: _Optional[float] = ...) -> None: ...

class WordGroup(_message.Message):
    __slots__ = ("name", "words")
    NAME_FIELD_NUMBER: _ClassVar[int]
    WORDS_FIELD_NUMBER: _ClassVar[int]
    name: str
    words: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, name: _Optional[str] = ..., words: _Optional[_Iterable[str]] = ...) -> None: ...

class DomainInfo(_message.Message):
    __slots__ = ("name", "description", "trajectory_length", "dt", "state_fields", "word_groups", "example_feedback", "model_version", "model_sha256", "embedding_dim", "metrics", "familiarity", "understanding", "display_unit", "display_scale", "plane_point", "step_sizes", "length_tolerance_fraction", "length_tolerance_min", "direction_tolerance_deg", "whole_units", "max_extrapolate_steps", "max_verified_extrapolate_steps", "input_rules")
    class MetricsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: float
        def __init__(self, key: _Optional[str] = ..., value: _Optional[float] = ...) -> None: ...
    NAME_FIELD_NUMBER: _ClassVar[int]
    DESCRIPTION_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_LENGTH_FIELD_NUMBER: _ClassVar[int]
    DT_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELDS_FIELD_NUMBER: _ClassVar[int]
    WORD_GROUPS_FIELD_NUMBER: _ClassVar[int]
    EXAMPLE_FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    MODEL_VERSION_FIELD_NUMBER: _ClassVar[int]
    MODEL_SHA256_FIELD_NUMBER: _ClassVar[int]
    EMBEDDING_DIM_FIELD_NUMBER: _ClassVar[int]
    METRICS_FIELD_NUMBER: _ClassVar[int]
    FAMILIARITY_FIELD_NUMBER: _ClassVar[int]
    UNDERSTANDING_FIELD_NUMBER: _ClassVar[int]
    DISPLAY_UNIT_FIELD_NUMBER: _ClassVar[int]
    DISPLAY_SCALE_FIELD_NUMBER: _ClassVar[int]
    PLANE_POINT_FIELD_NUMBER: _ClassVar[int]
    STEP_SIZES_FIELD_NUMBER: _ClassVar[int]
    LENGTH_TOLERANCE_FRACTION_FIELD_NUMBER: _ClassVar[int]
    LENGTH_TOLERANCE_MIN_FIELD_NUMBER: _ClassVar[int]
    DIRECTION_TOLERANCE_DEG_FIELD_NUMBER: _ClassVar[int]
    WHOLE_UNITS_FIELD_NUMBER: _ClassVar[int]
    MAX_EXTRAPOLATE_STEPS_FIELD_NUMBER: _ClassVar[int]
    MAX_VERIFIED_EXTRAPOLATE_STEPS_FIELD_NUMBER: _ClassVar[int]
    INPUT_RULES_FIELD_NUMBER: _ClassVar[int]
    name: str
    description: str
    trajectory_length: int
    dt: float
    state_fields: _containers.RepeatedCompositeFieldContainer[StateField]
    word_groups: _containers.RepeatedCompositeFieldContainer[WordGroup]
    example_feedback: _containers.RepeatedScalarFieldContainer[str]
    model_version: str
    model_sha256: str
    embedding_dim: int
    metrics: _containers.ScalarMap[str, float]
    familiarity: FamiliarityCalibration
    understanding: FeedbackUnderstanding
    display_unit: str
    display_scale: float
    plane_point: str
    step_sizes: _containers.RepeatedCompositeFieldContainer[StepSize]
    length_tolerance_fraction: float
    length_tolerance_min: float
    direction_tolerance_deg: float
    whole_units: bool
    max_extrapolate_steps: int
    max_verified_extrapolate_steps: int
    input_rules: InputRules
    def __init__(self, name: _Optional[str] = ..., description: _Optional[str] = ..., trajectory_length: _Optional[int] = ..., dt: _Optional[float] = ..., state_fields: _Optional[_Iterable[_Union[StateField, _Mapping]]] = ..., word_groups: _Optional[_Iterable[_Union[WordGroup, _Mapping]]] = ..., example_feedback: _Optional[_Iterable[str]] = ..., model_version: _Optional[str] = ..., model_sha256: _Optional[str] = ..., embedding_dim: _Optional[int] = ..., metrics: _Optional[_Mapping[str, float]] = ..., familiarity: _Optional[_Union[FamiliarityCalibration, _Mapping]] = ..., understanding: _Optional[_Union[FeedbackUnderstanding, _Mapping]] = ..., display_unit: _Optional[str] = ..., display_scale: _Optional[float] = ..., plane_point: _Optional[str] = ..., step_sizes: _Optional[_Iterable[_Union[StepSize, _Mapping]]] = ..., length_tolerance_fraction: _Optional[float] = ..., length_tolerance_min: _Optional[float] = ..., direction_tolerance_deg: _Optional[float] = ..., whole_units: _Optional[bool] = ..., max_extrapolate_steps: _Optional[int] = ..., max_verified_extrapolate_steps: _Optional[int] = ..., input_rules: _Optional[_Union[InputRules, _Mapping]] = ...) -> None: ...

class StepSize(_message.Message):
    __slots__ = ("label_text", "nominal", "decoded_median")
    LABEL_TEXT_FIELD_NUMBER: _ClassVar[int]
    NOMINAL_FIELD_NUMBER: _ClassVar[int]
    DECODED_MEDIAN_FIELD_NUMBER: _ClassVar[int]
    label_text: str
    nominal: float
    decoded_median: float
    def __init__(self, label_text: _Optional[str] = ..., nominal: _Optional[float] = ..., decoded_median: _Optional[float] = ...) -> None: ...

class Ask(_message.Message):
    __slots__ = ("dx", "dy", "sized", "steps")
    DX_FIELD_NUMBER: _ClassVar[int]
    DY_FIELD_NUMBER: _ClassVar[int]
    SIZED_FIELD_NUMBER: _ClassVar[int]
    STEPS_FIELD_NUMBER: _ClassVar[int]
    dx: float
    dy: float
    sized: bool
    steps: float
    def __init__(self, dx: _Optional[float] = ..., dy: _Optional[float] = ..., sized: _Optional[bool] = ..., steps: _Optional[float] = ...) -> None: ...

class Realization(_message.Message):
    __slots__ = ("met", "iterations", "seconds", "parts", "asked", "realized", "closest", "limit", "summary", "corrected", "first_verification", "reprojected")
    MET_FIELD_NUMBER: _ClassVar[int]
    ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    SECONDS_FIELD_NUMBER: _ClassVar[int]
    PARTS_FIELD_NUMBER: _ClassVar[int]
    ASKED_FIELD_NUMBER: _ClassVar[int]
    REALIZED_FIELD_NUMBER: _ClassVar[int]
    CLOSEST_FIELD_NUMBER: _ClassVar[int]
    LIMIT_FIELD_NUMBER: _ClassVar[int]
    SUMMARY_FIELD_NUMBER: _ClassVar[int]
    CORRECTED_FIELD_NUMBER: _ClassVar[int]
    FIRST_VERIFICATION_FIELD_NUMBER: _ClassVar[int]
    REPROJECTED_FIELD_NUMBER: _ClassVar[int]
    met: bool
    iterations: int
    seconds: float
    parts: _containers.RepeatedCompositeFieldContainer[LabelLambda]
    asked: Point2
    realized: Point2
    closest: Point2
    limit: str
    summary: str
    corrected: bool
    first_verification: str
    reprojected: bool
    def __init__(self, met: _Optional[bool] = ..., iterations: _Optional[int] = ..., seconds: _Optional[float] = ..., parts: _Optional[_Iterable[_Union[LabelLambda, _Mapping]]] = ..., asked: _Optional[_Union[Point2, _Mapping]] = ..., realized: _Optional[_Union[Point2, _Mapping]] = ..., closest: _Optional[_Union[Point2, _Mapping]] = ..., limit: _Optional[str] = ..., summary: _Optional[str] = ..., corrected: _Optional[bool] = ..., first_verification: _Optional[str] = ..., reprojected: _Optional[bool] = ...) -> None: ...

class LabelLambda(_message.Message):
    __slots__ = ("label_text",)
    LABEL_TEXT_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_FIELD_NUMBER: _ClassVar[int]
    label_text: str
    def __init__(self, label_text: _Optional[str] = ..., **kwargs) -> None: ...

class FeedbackUnderstanding(_message.Message):
    __slots__ = ("encoder", "encoder_version", "encoder_model", "threshold", "min_similarity", "sizes", "reversing", "needs_context", "max_words", "max_clauses", "sized_moves")
    ENCODER_FIELD_NUMBER: _ClassVar[int]
    ENCODER_VERSION_FIELD_NUMBER: _ClassVar[int]
    ENCODER_MODEL_FIELD_NUMBER: _ClassVar[int]
    THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    MIN_SIMILARITY_FIELD_NUMBER: _ClassVar[int]
    SIZES_FIELD_NUMBER: _ClassVar[int]
    REVERSING_FIELD_NUMBER: _ClassVar[int]
    NEEDS_CONTEXT_FIELD_NUMBER: _ClassVar[int]
    MAX_WORDS_FIELD_NUMBER: _ClassVar[int]
    MAX_CLAUSES_FIELD_NUMBER: _ClassVar[int]
    SIZED_MOVES_FIELD_NUMBER: _ClassVar[int]
    encoder: bool
    encoder_version: str
    encoder_model: str
    threshold: float
    min_similarity: float
    sizes: _containers.RepeatedCompositeFieldContainer[FeedbackSizeClass]
    reversing: _containers.RepeatedScalarFieldContainer[str]
    needs_context: _containers.RepeatedScalarFieldContainer[str]
    max_words: int
    max_clauses: int
    sized_moves: bool
    def __init__(self, encoder: _Optional[bool] = ..., encoder_version: _Optional[str] = ..., encoder_model: _Optional[str] = ..., threshold: _Optional[float] = ..., min_similarity: _Optional[float] = ..., sizes: _Optional[_Iterable[_Union[FeedbackSizeClass, _Mapping]]] = ..., reversing: _Optional[_Iterable[str]] = ..., needs_context: _Optional[_Iterable[str]] = ..., max_words: _Optional[int] = ..., max_clauses: _Optional[int] = ..., sized_moves: _Optional[bool] = ...) -> None: ...

class FeedbackSizeClass(_message.Message):
    __slots__ = ("name", "words")
    NAME_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_FIELD_NUMBER: _ClassVar[int]
    WORDS_FIELD_NUMBER: _ClassVar[int]
    name: str
    words: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, name: _Optional[str] = ..., words: _Optional[_Iterable[str]] = ..., **kwargs) -> None: ...

class FeedbackReading(_message.Message):
    __slots__ = ("label_text", "words", "size", "size_words", "confidence", "path", "clauses", "notes", "ask", "exact")
    LABEL_TEXT_FIELD_NUMBER: _ClassVar[int]
    WORDS_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_FIELD_NUMBER: _ClassVar[int]
    SIZE_FIELD_NUMBER: _ClassVar[int]
    SIZE_WORDS_FIELD_NUMBER: _ClassVar[int]
    CONFIDENCE_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    CLAUSES_FIELD_NUMBER: _ClassVar[int]
    NOTES_FIELD_NUMBER: _ClassVar[int]
    ASK_FIELD_NUMBER: _ClassVar[int]
    EXACT_FIELD_NUMBER: _ClassVar[int]
    label_text: str
    words: _containers.RepeatedCompositeFieldContainer[GroupWord]
    size: str
    size_words: _containers.RepeatedScalarFieldContainer[str]
    confidence: float
    path: ReadingPath
    clauses: _containers.RepeatedCompositeFieldContainer[FeedbackClauseReading]
    notes: _containers.RepeatedScalarFieldContainer[str]
    ask: Ask
    exact: bool
    def __init__(self, label_text: _Optional[str] = ..., words: _Optional[_Iterable[_Union[GroupWord, _Mapping]]] = ..., size: _Optional[str] = ..., size_words: _Optional[_Iterable[str]] = ..., confidence: _Optional[float] = ..., path: _Optional[_Union[ReadingPath, str]] = ..., clauses: _Optional[_Iterable[_Union[FeedbackClauseReading, _Mapping]]] = ..., notes: _Optional[_Iterable[str]] = ..., ask: _Optional[_Union[Ask, _Mapping]] = ..., exact: _Optional[bool] = ..., **kwargs) -> None: ...

class FeedbackClauseReading(_message.Message):
    __slots__ = ("text", "phrase", "direction", "size", "reversed", "negated", "confidence", "path")
    TEXT_FIELD_NUMBER: _ClassVar[int]
    PHRASE_FIELD_NUMBER: _ClassVar[int]
    DIRECTION_FIELD_NUMBER: _ClassVar[int]
    LAMBDA_FIELD_NUMBER: _ClassVar[int]
    SIZE_FIELD_NUMBER: _ClassVar[int]
    REVERSED_FIELD_NUMBER: _ClassVar[int]
    NEGATED_FIELD_NUMBER: _ClassVar[int]
    CONFIDENCE_FIELD_NUMBER: _ClassVar[int]
    PATH_FIELD_NUMBER: _ClassVar[int]
    text: str
    phrase: str
    direction: str
    size: str
    reversed: bool
    negated: bool
    confidence: float
    path: ReadingPath
    def __init__(self, text: _Optional[str] = ..., phrase: _Optional[str] = ..., direction: _Optional[str] = ..., size: _Optional[str] = ..., reversed: _Optional[bool] = ..., negated: _Optional[bool] = ..., confidence: _Optional[float] = ..., path: _Optional[_Union[ReadingPath, str]] = ..., **kwargs) -> None: ...

class Familiarity(_message.Message):
    __slots__ = ("reconstruction_error", "reconstruction_percentile", "nearest_distance", "nearest_percentile", "familiar", "consistency_error", "consistency_percentile", "error_probability", "error_flagged", "error_kind")
    RECONSTRUCTION_ERROR_FIELD_NUMBER: _ClassVar[int]
    RECONSTRUCTION_PERCENTILE_FIELD_NUMBER: _ClassVar[int]
    NEAREST_DISTANCE_FIELD_NUMBER: _ClassVar[int]
    NEAREST_PERCENTILE_FIELD_NUMBER: _ClassVar[int]
    FAMILIAR_FIELD_NUMBER: _ClassVar[int]
    CONSISTENCY_ERROR_FIELD_NUMBER: _ClassVar[int]
    CONSISTENCY_PERCENTILE_FIELD_NUMBER: _ClassVar[int]
    ERROR_PROBABILITY_FIELD_NUMBER: _ClassVar[int]
    ERROR_FLAGGED_FIELD_NUMBER: _ClassVar[int]
    ERROR_KIND_FIELD_NUMBER: _ClassVar[int]
    reconstruction_error: float
    reconstruction_percentile: float
    nearest_distance: float
    nearest_percentile: float
    familiar: bool
    consistency_error: float
    consistency_percentile: float
    error_probability: float
    error_flagged: bool
    error_kind: str
    def __init__(self, reconstruction_error: _Optional[float] = ..., reconstruction_percentile: _Optional[float] = ..., nearest_distance: _Optional[float] = ..., nearest_percentile: _Optional[float] = ..., familiar: _Optional[bool] = ..., consistency_error: _Optional[float] = ..., consistency_percentile: _Optional[float] = ..., error_probability: _Optional[float] = ..., error_flagged: _Optional[bool] = ..., error_kind: _Optional[str] = ...) -> None: ...

class FamiliarityCalibration(_message.Message):
    __slots__ = ("threshold_percentile", "reconstruction_threshold", "nearest_threshold", "validation_flag_rate", "random_actions_flag_rate", "wrong_layout_flag_rate", "consistency_threshold", "describe_error_auroc", "describe_error_threshold", "describe_false_alarm_rate", "describe_flag_rate", "adjust_error_auroc", "adjust_error_threshold", "adjust_false_alarm_rate", "adjust_flag_rate", "target_false_alarm_rate")
    THRESHOLD_PERCENTILE_FIELD_NUMBER: _ClassVar[int]
    RECONSTRUCTION_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    NEAREST_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    VALIDATION_FLAG_RATE_FIELD_NUMBER: _ClassVar[int]
    RANDOM_ACTIONS_FLAG_RATE_FIELD_NUMBER: _ClassVar[int]
    WRONG_LAYOUT_FLAG_RATE_FIELD_NUMBER: _ClassVar[int]
    CONSISTENCY_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    DESCRIBE_ERROR_AUROC_FIELD_NUMBER: _ClassVar[int]
    DESCRIBE_ERROR_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    DESCRIBE_FALSE_ALARM_RATE_FIELD_NUMBER: _ClassVar[int]
    DESCRIBE_FLAG_RATE_FIELD_NUMBER: _ClassVar[int]
    ADJUST_ERROR_AUROC_FIELD_NUMBER: _ClassVar[int]
    ADJUST_ERROR_THRESHOLD_FIELD_NUMBER: _ClassVar[int]
    ADJUST_FALSE_ALARM_RATE_FIELD_NUMBER: _ClassVar[int]
    ADJUST_FLAG_RATE_FIELD_NUMBER: _ClassVar[int]
    TARGET_FALSE_ALARM_RATE_FIELD_NUMBER: _ClassVar[int]
    threshold_percentile: float
    reconstruction_threshold: float
    nearest_threshold: float
    validation_flag_rate: float
    random_actions_flag_rate: float
    wrong_layout_flag_rate: float
    consistency_threshold: float
    describe_error_auroc: float
    describe_error_threshold: float
    describe_false_alarm_rate: float
    describe_flag_rate: float
    adjust_error_auroc: float
    adjust_error_threshold: float
    adjust_false_alarm_rate: float
    adjust_flag_rate: float
    target_false_alarm_rate: float
    def __init__(self, threshold_percentile: _Optional[float] = ..., reconstruction_threshold: _Optional[float] = ..., nearest_threshold: _Optional[float] = ..., validation_flag_rate: _Optional[float] = ..., random_actions_flag_rate: _Optional[float] = ..., wrong_layout_flag_rate: _Optional[float] = ..., consistency_threshold: _Optional[float] = ..., describe_error_auroc: _Optional[float] = ..., describe_error_threshold: _Optional[float] = ..., describe_false_alarm_rate: _Optional[float] = ..., describe_flag_rate: _Optional[float] = ..., adjust_error_auroc: _Optional[float] = ..., adjust_error_threshold: _Optional[float] = ..., adjust_false_alarm_rate: _Optional[float] = ..., adjust_flag_rate: _Optional[float] = ..., target_false_alarm_rate: _Optional[float] = ...) -> None: ...

class Limits(_message.Message):
    __slots__ = ("max_lambdas", "max_abs_lambda", "max_message_bytes", "max_feedback_chars", "max_concurrent_rpcs", "recording_allowed", "max_batch", "max_turns", "max_conversation_bytes", "max_recorded_batch", "max_fetch_streams", "fetch_stream_seconds")
    MAX_LAMBDAS_FIELD_NUMBER: _ClassVar[int]
    MAX_ABS_LAMBDA_FIELD_NUMBER: _ClassVar[int]
    MAX_MESSAGE_BYTES_FIELD_NUMBER: _ClassVar[int]
    MAX_FEEDBACK_CHARS_FIELD_NUMBER: _ClassVar[int]
    MAX_CONCURRENT_RPCS_FIELD_NUMBER: _ClassVar[int]
    RECORDING_ALLOWED_FIELD_NUMBER: _ClassVar[int]
    MAX_BATCH_FIELD_NUMBER: _ClassVar[int]
    MAX_TURNS_FIELD_NUMBER: _ClassVar[int]
    MAX_CONVERSATION_BYTES_FIELD_NUMBER: _ClassVar[int]
    MAX_RECORDED_BATCH_FIELD_NUMBER: _ClassVar[int]
    MAX_FETCH_STREAMS_FIELD_NUMBER: _ClassVar[int]
    FETCH_STREAM_SECONDS_FIELD_NUMBER: _ClassVar[int]
    max_lambdas: int
    max_abs_lambda: float
    max_message_bytes: int
    max_feedback_chars: int
    max_concurrent_rpcs: int
    recording_allowed: bool
    max_batch: int
    max_turns: int
    max_conversation_bytes: int
    max_recorded_batch: int
    max_fetch_streams: int
    fetch_stream_seconds: float
    def __init__(self, max_lambdas: _Optional[int] = ..., max_abs_lambda: _Optional[float] = ..., max_message_bytes: _Optional[int] = ..., max_feedback_chars: _Optional[int] = ..., max_concurrent_rpcs: _Optional[int] = ..., recording_allowed: _Optional[bool] = ..., max_batch: _Optional[int] = ..., max_turns: _Optional[int] = ..., max_conversation_bytes: _Optional[int] = ..., max_recorded_batch: _Optional[int] = ..., max_fetch_streams: _Optional[int] = ..., fetch_stream_seconds: _Optional[float] = ...) -> None: ...

class InfoResponse(_message.Message):
    __slots__ = ("domains", "default_domain", "server_version", "limits")
    DOMAINS_FIELD_NUMBER: _ClassVar[int]
    DEFAULT_DOMAIN_FIELD_NUMBER: _ClassVar[int]
    SERVER_VERSION_FIELD_NUMBER: _ClassVar[int]
    LIMITS_FIELD_NUMBER: _ClassVar[int]
    domains: _containers.RepeatedCompositeFieldContainer[DomainInfo]
    default_domain: str
    server_version: str
    limits: Limits
    def __init__(self, domains: _Optional[_Iterable[_Union[DomainInfo, _Mapping]]] = ..., default_domain: _Optional[str] = ..., server_version: _Optional[str] = ..., limits: _Optional[_Union[Limits, _Mapping]] = ...) -> None: ...

class ParsedFeedback(_message.Message):
    __slots__ = ("text", "words")
    TEXT_FIELD_NUMBER: _ClassVar[int]
    WORDS_FIELD_NUMBER: _ClassVar[int]
    text: str
    words: _containers.RepeatedCompositeFieldContainer[GroupWord]
    def __init__(self, text: _Optional[str] = ..., words: _Optional[_Iterable[_Union[GroupWord, _Mapping]]] = ...) -> None: ...

class GroupWord(_message.Message):
    __slots__ = ("group", "word")
    GROUP_FIELD_NUMBER: _ClassVar[int]
    WORD_FIELD_NUMBER: _ClassVar[int]
    group: str
    word: str
    def __init__(self, group: _Optional[str] = ..., word: _Optional[str] = ...) -> None: ...

class EncodeRequest(_message.Message):
    __slots__ = ("domain", "trajectory", "feedback", "feedbacks", "input_layout")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    FEEDBACKS_FIELD_NUMBER: _ClassVar[int]
    INPUT_LAYOUT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    trajectory: Tensor
    feedback: str
    feedbacks: _containers.RepeatedScalarFieldContainer[str]
    input_layout: InputLayout
    def __init__(self, domain: _Optional[str] = ..., trajectory: _Optional[_Union[Tensor, _Mapping]] = ..., feedback: _Optional[str] = ..., feedbacks: _Optional[_Iterable[str]] = ..., input_layout: _Optional[_Union[InputLayout, _Mapping]] = ...) -> None: ...

class EncodeResponse(_message.Message):
    __slots__ = ("domain", "embedding", "feedback", "familiarity", "items", "reading", "input_report")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    EMBEDDING_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    FAMILIARITY_FIELD_NUMBER: _ClassVar[int]
    ITEMS_FIELD_NUMBER: _ClassVar[int]
    READING_FIELD_NUMBER: _ClassVar[int]
    INPUT_REPORT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    embedding: Tensor
    feedback: ParsedFeedback
    familiarity: Familiarity
    items: _containers.RepeatedCompositeFieldContainer[EncodeResponse]
    reading: FeedbackReading
    input_report: InputReport
    def __init__(self, domain: _Optional[str] = ..., embedding: _Optional[_Union[Tensor, _Mapping]] = ..., feedback: _Optional[_Union[ParsedFeedback, _Mapping]] = ..., familiarity: _Optional[_Union[Familiarity, _Mapping]] = ..., items: _Optional[_Iterable[_Union[EncodeResponse, _Mapping]]] = ..., reading: _Optional[_Union[FeedbackReading, _Mapping]] = ..., input_report: _Optional[_Union[InputReport, _Mapping]] = ...) -> None: ...

class Verification(_message.Message):
    __slots__ = ("passed", "summary", "realized", "actions", "tracking_rmse", "decoded_final", "realized_final", "original_final", "realized_change", "requested_direction", "angle_deg", "angle_threshold_deg", "direction_ok", "illegal_steps", "off_grid_states", "executed_by", "sized", "asked_change", "size_ok", "length_tolerance", "direction_tolerance_deg", "saturated", "limit")
    PASSED_FIELD_NUMBER: _ClassVar[int]
    SUMMARY_FIELD_NUMBER: _ClassVar[int]
    REALIZED_FIELD_NUMBER: _ClassVar[int]
    ACTIONS_FIELD_NUMBER: _ClassVar[int]
    TRACKING_RMSE_FIELD_NUMBER: _ClassVar[int]
    DECODED_FINAL_FIELD_NUMBER: _ClassVar[int]
    REALIZED_FINAL_FIELD_NUMBER: _ClassVar[int]
    ORIGINAL_FINAL_FIELD_NUMBER: _ClassVar[int]
    REALIZED_CHANGE_FIELD_NUMBER: _ClassVar[int]
    REQUESTED_DIRECTION_FIELD_NUMBER: _ClassVar[int]
    ANGLE_DEG_FIELD_NUMBER: _ClassVar[int]
    ANGLE_THRESHOLD_DEG_FIELD_NUMBER: _ClassVar[int]
    DIRECTION_OK_FIELD_NUMBER: _ClassVar[int]
    ILLEGAL_STEPS_FIELD_NUMBER: _ClassVar[int]
    OFF_GRID_STATES_FIELD_NUMBER: _ClassVar[int]
    EXECUTED_BY_FIELD_NUMBER: _ClassVar[int]
    SIZED_FIELD_NUMBER: _ClassVar[int]
    ASKED_CHANGE_FIELD_NUMBER: _ClassVar[int]
    SIZE_OK_FIELD_NUMBER: _ClassVar[int]
    LENGTH_TOLERANCE_FIELD_NUMBER: _ClassVar[int]
    DIRECTION_TOLERANCE_DEG_FIELD_NUMBER: _ClassVar[int]
    SATURATED_FIELD_NUMBER: _ClassVar[int]
    LIMIT_FIELD_NUMBER: _ClassVar[int]
    passed: bool
    summary: str
    realized: Tensor
    actions: Tensor
    tracking_rmse: float
    decoded_final: Point2
    realized_final: Point2
    original_final: Point2
    realized_change: Point2
    requested_direction: Point2
    angle_deg: float
    angle_threshold_deg: float
    direction_ok: bool
    illegal_steps: _containers.RepeatedScalarFieldContainer[int]
    off_grid_states: _containers.RepeatedScalarFieldContainer[int]
    executed_by: Executor
    sized: bool
    asked_change: Point2
    size_ok: bool
    length_tolerance: float
    direction_tolerance_deg: float
    saturated: bool
    limit: str
    def __init__(self, passed: _Optional[bool] = ..., summary: _Optional[str] = ..., realized: _Optional[_Union[Tensor, _Mapping]] = ..., actions: _Optional[_Union[Tensor, _Mapping]] = ..., tracking_rmse: _Optional[float] = ..., decoded_final: _Optional[_Union[Point2, _Mapping]] = ..., realized_final: _Optional[_Union[Point2, _Mapping]] = ..., original_final: _Optional[_Union[Point2, _Mapping]] = ..., realized_change: _Optional[_Union[Point2, _Mapping]] = ..., requested_direction: _Optional[_Union[Point2, _Mapping]] = ..., angle_deg: _Optional[float] = ..., angle_threshold_deg: _Optional[float] = ..., direction_ok: _Optional[bool] = ..., illegal_steps: _Optional[_Iterable[int]] = ..., off_grid_states: _Optional[_Iterable[int]] = ..., executed_by: _Optional[_Union[Executor, str]] = ..., sized: _Optional[bool] = ..., asked_change: _Optional[_Union[Point2, _Mapping]] = ..., size_ok: _Optional[bool] = ..., length_tolerance: _Optional[float] = ..., direction_tolerance_deg: _Optional[float] = ..., saturated: _Optional[bool] = ..., limit: _Optional[str] = ...) -> None: ...

class Turn(_message.Message):
    __slots__ = ("domain", "feedback", "ask", "intended_total", "executed", "read_as", "kind", "refers_to", "total", "verified", "passed", "started_from")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    ASK_FIELD_NUMBER: _ClassVar[int]
    INTENDED_TOTAL_FIELD_NUMBER: _ClassVar[int]
    EXECUTED_FIELD_NUMBER: _ClassVar[int]
    READ_AS_FIELD_NUMBER: _ClassVar[int]
    KIND_FIELD_NUMBER: _ClassVar[int]
    REFERS_TO_FIELD_NUMBER: _ClassVar[int]
    TOTAL_FIELD_NUMBER: _ClassVar[int]
    VERIFIED_FIELD_NUMBER: _ClassVar[int]
    PASSED_FIELD_NUMBER: _ClassVar[int]
    STARTED_FROM_FIELD_NUMBER: _ClassVar[int]
    domain: str
    feedback: str
    ask: Ask
    intended_total: Ask
    executed: Tensor
    read_as: str
    kind: TurnKind
    refers_to: _containers.RepeatedScalarFieldContainer[int]
    total: Ask
    verified: bool
    passed: bool
    started_from: int
    def __init__(self, domain: _Optional[str] = ..., feedback: _Optional[str] = ..., ask: _Optional[_Union[Ask, _Mapping]] = ..., intended_total: _Optional[_Union[Ask, _Mapping]] = ..., executed: _Optional[_Union[Tensor, _Mapping]] = ..., read_as: _Optional[str] = ..., kind: _Optional[_Union[TurnKind, str]] = ..., refers_to: _Optional[_Iterable[int]] = ..., total: _Optional[_Union[Ask, _Mapping]] = ..., verified: _Optional[bool] = ..., passed: _Optional[bool] = ..., started_from: _Optional[int] = ...) -> None: ...

class Conversation(_message.Message):
    __slots__ = ("start", "turns")
    START_FIELD_NUMBER: _ClassVar[int]
    TURNS_FIELD_NUMBER: _ClassVar[int]
    start: Tensor
    turns: _containers.RepeatedCompositeFieldContainer[Turn]
    def __init__(self, start: _Optional[_Union[Tensor, _Mapping]] = ..., turns: _Optional[_Iterable[_Union[Turn, _Mapping]]] = ...) -> None: ...

class AdjustRequest(_message.Message):
    __slots__ = ("domain", "trajectory", "feedback", "verify", "record", "decoding", "ask", "strict", "conversation", "feedbacks", "input_layout", "open_loop")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    VERIFY_FIELD_NUMBER: _ClassVar[int]
    RECORD_FIELD_NUMBER: _ClassVar[int]
    DECODING_FIELD_NUMBER: _ClassVar[int]
    ASK_FIELD_NUMBER: _ClassVar[int]
    STRICT_FIELD_NUMBER: _ClassVar[int]
    CONVERSATION_FIELD_NUMBER: _ClassVar[int]
    FEEDBACKS_FIELD_NUMBER: _ClassVar[int]
    INPUT_LAYOUT_FIELD_NUMBER: _ClassVar[int]
    OPEN_LOOP_FIELD_NUMBER: _ClassVar[int]
    domain: str
    trajectory: Tensor
    feedback: str
    verify: bool
    record: bool
    decoding: Decoding
    ask: Ask
    strict: bool
    conversation: Conversation
    feedbacks: _containers.RepeatedScalarFieldContainer[str]
    input_layout: InputLayout
    open_loop: bool
    def __init__(self, domain: _Optional[str] = ..., trajectory: _Optional[_Union[Tensor, _Mapping]] = ..., feedback: _Optional[str] = ..., verify: _Optional[bool] = ..., record: _Optional[bool] = ..., decoding: _Optional[_Union[Decoding, str]] = ..., ask: _Optional[_Union[Ask, _Mapping]] = ..., strict: _Optional[bool] = ..., conversation: _Optional[_Union[Conversation, _Mapping]] = ..., feedbacks: _Optional[_Iterable[str]] = ..., input_layout: _Optional[_Union[InputLayout, _Mapping]] = ..., open_loop: _Optional[bool] = ...) -> None: ...

class AdjustResponse(_message.Message):
    __slots__ = ("domain", "trajectory", "feedback", "point_before", "point_after", "verification", "recording", "familiarity", "decoding", "items", "reading", "realization", "turn", "input_report")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    POINT_BEFORE_FIELD_NUMBER: _ClassVar[int]
    POINT_AFTER_FIELD_NUMBER: _ClassVar[int]
    VERIFICATION_FIELD_NUMBER: _ClassVar[int]
    RECORDING_FIELD_NUMBER: _ClassVar[int]
    FAMILIARITY_FIELD_NUMBER: _ClassVar[int]
    DECODING_FIELD_NUMBER: _ClassVar[int]
    ITEMS_FIELD_NUMBER: _ClassVar[int]
    READING_FIELD_NUMBER: _ClassVar[int]
    REALIZATION_FIELD_NUMBER: _ClassVar[int]
    TURN_FIELD_NUMBER: _ClassVar[int]
    INPUT_REPORT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    trajectory: Tensor
    feedback: ParsedFeedback
    point_before: Tensor
    point_after: Tensor
    verification: Verification
    recording: str
    familiarity: Familiarity
    decoding: Decoding
    items: _containers.RepeatedCompositeFieldContainer[AdjustResponse]
    reading: FeedbackReading
    realization: Realization
    turn: Turn
    input_report: InputReport
    def __init__(self, domain: _Optional[str] = ..., trajectory: _Optional[_Union[Tensor, _Mapping]] = ..., feedback: _Optional[_Union[ParsedFeedback, _Mapping]] = ..., point_before: _Optional[_Union[Tensor, _Mapping]] = ..., point_after: _Optional[_Union[Tensor, _Mapping]] = ..., verification: _Optional[_Union[Verification, _Mapping]] = ..., recording: _Optional[str] = ..., familiarity: _Optional[_Union[Familiarity, _Mapping]] = ..., decoding: _Optional[_Union[Decoding, str]] = ..., items: _Optional[_Iterable[_Union[AdjustResponse, _Mapping]]] = ..., reading: _Optional[_Union[FeedbackReading, _Mapping]] = ..., realization: _Optional[_Union[Realization, _Mapping]] = ..., turn: _Optional[_Union[Turn, _Mapping]] = ..., input_report: _Optional[_Union[InputReport, _Mapping]] = ...) -> None: ...

class DescribeRequest(_message.Message):
    __slots__ = ("domain", "before", "after", "record", "input_layout")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    BEFORE_FIELD_NUMBER: _ClassVar[int]
    AFTER_FIELD_NUMBER: _ClassVar[int]
    RECORD_FIELD_NUMBER: _ClassVar[int]
    INPUT_LAYOUT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    before: Tensor
    after: Tensor
    record: bool
    input_layout: InputLayout
    def __init__(self, domain: _Optional[str] = ..., before: _Optional[_Union[Tensor, _Mapping]] = ..., after: _Optional[_Union[Tensor, _Mapping]] = ..., record: _Optional[bool] = ..., input_layout: _Optional[_Union[InputLayout, _Mapping]] = ...) -> None: ...

class GroupDistribution(_message.Message):
    __slots__ = ("group", "words", "probabilities")
    GROUP_FIELD_NUMBER: _ClassVar[int]
    WORDS_FIELD_NUMBER: _ClassVar[int]
    PROBABILITIES_FIELD_NUMBER: _ClassVar[int]
    group: str
    words: _containers.RepeatedScalarFieldContainer[str]
    probabilities: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, group: _Optional[str] = ..., words: _Optional[_Iterable[str]] = ..., probabilities: _Optional[_Iterable[float]] = ...) -> None: ...

class DescribeResponse(_message.Message):
    __slots__ = ("domain", "text", "feedback", "distributions", "confidence", "point_before", "point_after", "recording", "familiarity_before", "familiarity_after", "items", "change", "sized_text", "input_report")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    TEXT_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    DISTRIBUTIONS_FIELD_NUMBER: _ClassVar[int]
    CONFIDENCE_FIELD_NUMBER: _ClassVar[int]
    POINT_BEFORE_FIELD_NUMBER: _ClassVar[int]
    POINT_AFTER_FIELD_NUMBER: _ClassVar[int]
    RECORDING_FIELD_NUMBER: _ClassVar[int]
    FAMILIARITY_BEFORE_FIELD_NUMBER: _ClassVar[int]
    FAMILIARITY_AFTER_FIELD_NUMBER: _ClassVar[int]
    ITEMS_FIELD_NUMBER: _ClassVar[int]
    CHANGE_FIELD_NUMBER: _ClassVar[int]
    SIZED_TEXT_FIELD_NUMBER: _ClassVar[int]
    INPUT_REPORT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    text: str
    feedback: ParsedFeedback
    distributions: _containers.RepeatedCompositeFieldContainer[GroupDistribution]
    confidence: float
    point_before: Tensor
    point_after: Tensor
    recording: str
    familiarity_before: Familiarity
    familiarity_after: Familiarity
    items: _containers.RepeatedCompositeFieldContainer[DescribeResponse]
    change: Ask
    sized_text: str
    input_report: InputReport
    def __init__(self, domain: _Optional[str] = ..., text: _Optional[str] = ..., feedback: _Optional[_Union[ParsedFeedback, _Mapping]] = ..., distributions: _Optional[_Iterable[_Union[GroupDistribution, _Mapping]]] = ..., confidence: _Optional[float] = ..., point_before: _Optional[_Union[Tensor, _Mapping]] = ..., point_after: _Optional[_Union[Tensor, _Mapping]] = ..., recording: _Optional[str] = ..., familiarity_before: _Optional[_Union[Familiarity, _Mapping]] = ..., familiarity_after: _Optional[_Union[Familiarity, _Mapping]] = ..., items: _Optional[_Iterable[_Union[DescribeResponse, _Mapping]]] = ..., change: _Optional[_Union[Ask, _Mapping]] = ..., sized_text: _Optional[str] = ..., input_report: _Optional[_Union[InputReport, _Mapping]] = ...) -> None: ...

class LambdaRange(_message.Message):
    __slots__ = ("start", "stop", "count")
    START_FIELD_NUMBER: _ClassVar[int]
    STOP_FIELD_NUMBER: _ClassVar[int]
    COUNT_FIELD_NUMBER: _ClassVar[int]
    start: float
    stop: float
    count: int
    def __init__(self, start: _Optional[float] = ..., stop: _Optional[float] = ..., count: _Optional[int] = ...) -> None: ...

class ExtrapolateRequest(_message.Message):
    __slots__ = ("domain", "trajectory", "feedback", "lambdas", "range", "verify", "record", "decoding", "ask", "strict", "feedbacks", "input_layout")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    LAMBDAS_FIELD_NUMBER: _ClassVar[int]
    RANGE_FIELD_NUMBER: _ClassVar[int]
    VERIFY_FIELD_NUMBER: _ClassVar[int]
    RECORD_FIELD_NUMBER: _ClassVar[int]
    DECODING_FIELD_NUMBER: _ClassVar[int]
    ASK_FIELD_NUMBER: _ClassVar[int]
    STRICT_FIELD_NUMBER: _ClassVar[int]
    FEEDBACKS_FIELD_NUMBER: _ClassVar[int]
    INPUT_LAYOUT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    trajectory: Tensor
    feedback: str
    lambdas: _containers.RepeatedScalarFieldContainer[float]
    range: LambdaRange
    verify: bool
    record: bool
    decoding: Decoding
    ask: Ask
    strict: bool
    feedbacks: _containers.RepeatedScalarFieldContainer[str]
    input_layout: InputLayout
    def __init__(self, domain: _Optional[str] = ..., trajectory: _Optional[_Union[Tensor, _Mapping]] = ..., feedback: _Optional[str] = ..., lambdas: _Optional[_Iterable[float]] = ..., range: _Optional[_Union[LambdaRange, _Mapping]] = ..., verify: _Optional[bool] = ..., record: _Optional[bool] = ..., decoding: _Optional[_Union[Decoding, str]] = ..., ask: _Optional[_Union[Ask, _Mapping]] = ..., strict: _Optional[bool] = ..., feedbacks: _Optional[_Iterable[str]] = ..., input_layout: _Optional[_Union[InputLayout, _Mapping]] = ...) -> None: ...

class ExtrapolationStep(_message.Message):
    __slots__ = ("trajectory", "point", "final_position", "verification")
    LAMBDA_FIELD_NUMBER: _ClassVar[int]
    TRAJECTORY_FIELD_NUMBER: _ClassVar[int]
    POINT_FIELD_NUMBER: _ClassVar[int]
    FINAL_POSITION_FIELD_NUMBER: _ClassVar[int]
    VERIFICATION_FIELD_NUMBER: _ClassVar[int]
    trajectory: Tensor
    point: Tensor
    final_position: Point2
    verification: Verification
    def __init__(self, trajectory: _Optional[_Union[Tensor, _Mapping]] = ..., point: _Optional[_Union[Tensor, _Mapping]] = ..., final_position: _Optional[_Union[Point2, _Mapping]] = ..., verification: _Optional[_Union[Verification, _Mapping]] = ..., **kwargs) -> None: ...

class ExtrapolateResponse(_message.Message):
    __slots__ = ("domain", "feedback", "steps", "recording", "familiarity", "decoding", "items", "reading", "input_report")
    DOMAIN_FIELD_NUMBER: _ClassVar[int]
    FEEDBACK_FIELD_NUMBER: _ClassVar[int]
    STEPS_FIELD_NUMBER: _ClassVar[int]
    RECORDING_FIELD_NUMBER: _ClassVar[int]
    FAMILIARITY_FIELD_NUMBER: _ClassVar[int]
    DECODING_FIELD_NUMBER: _ClassVar[int]
    ITEMS_FIELD_NUMBER: _ClassVar[int]
    READING_FIELD_NUMBER: _ClassVar[int]
    INPUT_REPORT_FIELD_NUMBER: _ClassVar[int]
    domain: str
    feedback: ParsedFeedback
    steps: _containers.RepeatedCompositeFieldContainer[ExtrapolationStep]
    recording: str
    familiarity: Familiarity
    decoding: Decoding
    items: _containers.RepeatedCompositeFieldContainer[ExtrapolateResponse]
    reading: FeedbackReading
    input_report: InputReport
    def __init__(self, domain: _Optional[str] = ..., feedback: _Optional[_Union[ParsedFeedback, _Mapping]] = ..., steps: _Optional[_Iterable[_Union[ExtrapolationStep, _Mapping]]] = ..., recording: _Optional[str] = ..., familiarity: _Optional[_Union[Familiarity, _Mapping]] = ..., decoding: _Optional[_Union[Decoding, str]] = ..., items: _Optional[_Iterable[_Union[ExtrapolateResponse, _Mapping]]] = ..., reading: _Optional[_Union[FeedbackReading, _Mapping]] = ..., input_report: _Optional[_Union[InputReport, _Mapping]] = ...) -> None: ...

class EchoRequest(_message.Message):
    __slots__ = ("payload",)
    PAYLOAD_FIELD_NUMBER: _ClassVar[int]
    payload: bytes
    def __init__(self, payload: _Optional[bytes] = ...) -> None: ...

class EchoResponse(_message.Message):
    __slots__ = ("payload",)
    PAYLOAD_FIELD_NUMBER: _ClassVar[int]
    payload: bytes
    def __init__(self, payload: _Optional[bytes] = ...) -> None: ...

class FetchRecordingRequest(_message.Message):
    __slots__ = ("name",)
    NAME_FIELD_NUMBER: _ClassVar[int]
    name: str
    def __init__(self, name: _Optional[str] = ...) -> None: ...

class RecordingPiece(_message.Message):
    __slots__ = ("data", "offset", "total_bytes")
    DATA_FIELD_NUMBER: _ClassVar[int]
    OFFSET_FIELD_NUMBER: _ClassVar[int]
    TOTAL_BYTES_FIELD_NUMBER: _ClassVar[int]
    data: bytes
    offset: int
    total_bytes: int
    def __init__(self, data: _Optional[bytes] = ..., offset: _Optional[int] = ..., total_bytes: _Optional[int] = ...) -> None: ...
