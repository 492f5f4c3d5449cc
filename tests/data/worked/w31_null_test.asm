; W31: NULL-pointer test with AND [GPBB ch.21]. Stated: 4 cycles: AGI on EBX from AND
; EBX,EBX plus a lockstep-idle V slot; `TEST EBX,EBX` removes the AGI (implied 3 cycles).
; P5, JZ predicted not taken (Ptr is not NULL). EBP points at data ([EBP-8] is readable).
.586
.MODEL FLAT
.DATA
ALIGN 32
frame   DD      8 DUP(9)
target  DD      5
Ptr     DD      target
.CODE
w31 PROC
        PUSH    EBP
        MOV     EBP, OFFSET frame + 16
        CLD
; PMMX-BEGIN and_test
push ebx          ;U-pipe cycle 1
mov  ebx,[Ptr]    ;V-pipe cycle 1
and  ebx,ebx      ;U-pipe cycle 2
jz   short IsNull ;V-pipe cycle 2
mov  eax,[ebx]    ;U-pipe cycle 3 AGI stall
mov  edx,[ebp-8]  ;V-pipe cycle 3 lockstep idle
                  ;U-pipe cycle 4 mov eax,[ebx]
                  ;V-pipe cycle 4 mov edx,[ebp-8]
; PMMX-END
        CLD
        POP     EBX
        CLD
; PMMX-BEGIN test_test
push ebx
mov  ebx,[Ptr]
test ebx,ebx
jz   short IsNull
mov  eax,[ebx]
mov  edx,[ebp-8]
; PMMX-END
        CLD
        POP     EBX
IsNull:
        POP     EBP
        RET
w31 ENDP
END w31
