; W35: implicit-ESP instructions pair [GPBB ch.21]. Stated: 3 cycles: all six instructions
; pair. P5, cached, call predicted. FooTilde starts with the harness's CLD and pops the
; four pushes' worth of stack in the caller.
.586
.MODEL FLAT
.DATA
MemVar  DD      3
.CODE
w35 PROC
        CLD
; PMMX-BEGIN w35
mov  eax,[MemVar] ;U-pipe cycle 1
push esi          ;V-pipe cycle 1
push eax          ;U-pipe cycle 2
push edi          ;V-pipe cycle 2
push ebx          ;U-pipe cycle 3
call FooTilde     ;V-pipe cycle 3
; PMMX-END
        ADD     ESP, 16
        RET
w35 ENDP

FooTilde PROC
        CLD
        RET
FooTilde ENDP
END w35
