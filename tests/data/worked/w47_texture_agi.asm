; W47: AGI in the texture mapper [GPBB ch.58]. Stated: MOV BL,[ESI] in cycle 3 (cycle 2
; lost to the AGI on ESI). P5, texture cached.
.586
.MODEL FLAT
.DATA
ALIGN 32
texture DB      64 DUP(3)
.CODE
w47 PROC
        MOV     ESI, OFFSET texture
        MOV     ECX, 4
        CLD
; PMMX-BEGIN w47
ADD ESI,ECX     ;cycle 1 U-pipe
AND DH,NOT 80H  ;cycle 1 V-pipe
                ;cycle 2 idle AGI on ESI
MOV BL,[ESI]    ;cycle 3 U-pipe
ADD EDX,EBP     ;cycle 3 V-pipe
; PMMX-END
        CLD
        RET
w47 ENDP
END w47
