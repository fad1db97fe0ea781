uint64 timestamp
uint16 a
