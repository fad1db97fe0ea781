# A message with every kind of field the generator supports.
uint64 timestamp	# time since boot (us)
uint8 MODE_A = 1	# a constant
float32 GAIN = 0.5
uint8 ORB_QUEUE_LENGTH = 4
bool flag
char letter
int8 i8
uint8 u8
int16 i16
uint16 u16
int32 i32
uint32 u32
int64 i64
float32 f32
float64 f64
float32[3] vec	# an array
Inner inner	# a nested message
Inner[2] inners
# TOPICS every_kind every_kind_copy
