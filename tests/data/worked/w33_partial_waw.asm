; W33: WAW on a partial register [GPBB ch.21]. Stated: 2 cycles. P5.
.586
.MODEL FLAT
.DATA
Var     DB      7
.CODE
w33 PROC
        CLD
; PMMX-BEGIN w33
sub eax,eax   ;U-pipe cycle 1
              ;V-pipe idle cycle 1
              ; due to register contention
mov al,[Var]  ;U-pipe cycle 2
; PMMX-END
        CLD
        RET
w33 ENDP
END w33
